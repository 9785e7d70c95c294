// SSILVB/Color.fxh: the back buffer's encoding. ReShade reports it in BUFFER_COLOR_SPACE (ReShade 5+):
// 1 sRGB (SDR, display-encoded), 2 scRGB (linear, HDR). vkBasalt defines nothing: its back buffers are SDR.
#ifndef SSILVB_COLOR_FXH
#define SSILVB_COLOR_FXH

#if defined(BUFFER_COLOR_SPACE) && (BUFFER_COLOR_SPACE == 2)
  #define SSILVB_COLOR_LINEAR 1
#else
  #define SSILVB_COLOR_LINEAR 0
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

// IEC 61966-2-1 sRGB transfer functions.
float3 SSILVB_ToLinear(float3 c)
{
#if SSILVB_COLOR_LINEAR
    return c;
#else
    c = saturate(c);
    return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
#endif
}

float3 SSILVB_FromLinear(float3 c)
{
#if SSILVB_COLOR_LINEAR
    return c;
#else
    c = saturate(c);
    return c <= 0.0031308 ? c * 12.92 : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
#endif
}

#endif // SSILVB_COLOR_FXH
