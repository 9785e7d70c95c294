// SSILVB/Color.fxh: the back buffer's encoding. ReShade reports it in BUFFER_COLOR_SPACE (ReShade 5+):
// 1 sRGB (SDR, display-encoded), 2 scRGB (linear, HDR), 3 HDR10 (SMPTE ST 2084 "PQ", BT.2020 primaries),
// 4 HLG (ITU-R BT.2100 hybrid log-gamma, BT.2020 primaries). vkBasalt defines nothing: its back buffers are SDR.
// The effect works in linear BT.709 light on scRGB's scale (1.0 = 80 cd/m2) whatever the back buffer holds, so
// its luminance weights and its thresholds mean the same thing in every colour space.
#ifndef _SSILVB_COLOR_FXH
#define _SSILVB_COLOR_FXH

#if defined(BUFFER_COLOR_SPACE)
  #define SSILVB_COLOR_SPACE BUFFER_COLOR_SPACE
#else
  #define SSILVB_COLOR_SPACE 1
#endif

// NaN and infinities (which HDR games do present) become 0, so one bad pixel cannot spread through the
// denoiser and every sample that sees it. Written per component: NaN fails every comparison.
float3 SSILVB_Sanitize(float3 c)
{
    c.r = (abs(c.r) < 65504.0) ? c.r : 0.0;
    c.g = (abs(c.g) < 65504.0) ? c.g : 0.0;
    c.b = (abs(c.b) < 65504.0) ? c.b : 0.0;
    return c;
}

// BT.2020 and BT.709 share the D65 white; these matrices follow from the two sets of primaries (ITU-R BT.2087
// gives the same to four digits).
float3 SSILVB_Rec709FromRec2020(float3 c)
{
    return float3(dot(float3(1.6604910, -0.5876411, -0.0728499), c),
                  dot(float3(-0.1245505, 1.1328999, -0.0083494), c),
                  dot(float3(-0.0181508, -0.1005789, 1.1187297), c));
}

float3 SSILVB_Rec2020FromRec709(float3 c)
{
    return float3(dot(float3(0.6274039, 0.3292830, 0.0433131), c),
                  dot(float3(0.0690973, 0.9195404, 0.0113623), c),
                  dot(float3(0.0163914, 0.0880133, 0.8955953), c));
}

// SMPTE ST 2084 (PQ): signal in [0, 1] <-> absolute luminance, 0 to 10000 cd/m2.
static const float SSILVB_PQ_M1 = 2610.0 / 16384.0;
static const float SSILVB_PQ_M2 = 2523.0 / 4096.0 * 128.0;
static const float SSILVB_PQ_C1 = 3424.0 / 4096.0;
static const float SSILVB_PQ_C2 = 2413.0 / 4096.0 * 32.0;
static const float SSILVB_PQ_C3 = 2392.0 / 4096.0 * 32.0;

float3 SSILVB_NitsFromPQ(float3 e)
{
    float3 p = pow(saturate(e), 1.0 / SSILVB_PQ_M2);
    return 10000.0 * pow(max(p - SSILVB_PQ_C1, 0.0) / (SSILVB_PQ_C2 - SSILVB_PQ_C3 * p), 1.0 / SSILVB_PQ_M1);
}

float3 SSILVB_PQFromNits(float3 y)
{
    float3 l = pow(saturate(y / 10000.0), SSILVB_PQ_M1);
    return pow((SSILVB_PQ_C1 + SSILVB_PQ_C2 * l) / (1.0 + SSILVB_PQ_C3 * l), SSILVB_PQ_M2);
}

// ITU-R BT.2100 HLG: signal in [0, 1] <-> scene light in [0, 1] (the inverse OETF and the OETF; the display's
// OOTF is left to the display). Scene light 1 is taken as the nominal 1000 cd/m2 peak.
static const float SSILVB_HLG_A = 0.17883277;
static const float SSILVB_HLG_B = 0.28466892;
static const float SSILVB_HLG_C = 0.55991073;

float3 SSILVB_SceneFromHLG(float3 e)
{
    e = saturate(e);
    return e <= 0.5 ? e * e / 3.0 : (exp((e - SSILVB_HLG_C) / SSILVB_HLG_A) + SSILVB_HLG_B) / 12.0;
}

float3 SSILVB_HLGFromScene(float3 s)
{
    s = saturate(s);
    return s <= 1.0 / 12.0 ? sqrt(3.0 * s) : SSILVB_HLG_A * log(max(12.0 * s - SSILVB_HLG_B, 1e-6)) + SSILVB_HLG_C;
}

// The back buffer's values -> linear BT.709 light (scRGB's scale), and back. sRGB: IEC 61966-2-1.
float3 SSILVB_ToLinear(float3 c)
{
#if SSILVB_COLOR_SPACE == 2
    return c;
#elif SSILVB_COLOR_SPACE == 3
    return SSILVB_Rec709FromRec2020(SSILVB_NitsFromPQ(c) / 80.0);
#elif SSILVB_COLOR_SPACE == 4
    return SSILVB_Rec709FromRec2020(SSILVB_SceneFromHLG(c) * (1000.0 / 80.0));
#else
    c = saturate(c);
    return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
#endif
}

float3 SSILVB_FromLinear(float3 c)
{
#if SSILVB_COLOR_SPACE == 2
    return c;
#elif SSILVB_COLOR_SPACE == 3
    return SSILVB_PQFromNits(max(SSILVB_Rec2020FromRec709(c), 0.0) * 80.0);
#elif SSILVB_COLOR_SPACE == 4
    return SSILVB_HLGFromScene(max(SSILVB_Rec2020FromRec709(c), 0.0) * (80.0 / 1000.0));
#else
    c = saturate(c);
    return c <= 0.0031308 ? c * 12.92 : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
#endif
}

#endif // _SSILVB_COLOR_FXH
