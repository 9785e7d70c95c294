// SSILVB/Composite.fxh: how the slice pass's results change the game's frame.
//
// The model. A game presents, per pixel, C = albedo (direct + ambient) + emission: direct light from the sun and
// lamps (with the game's shadows) and an ambient term that stands for the light of the sky and the scene,
// usually unoccluded. The truth is albedo (direct + ambient V + indirect) + emission, with V the share of the
// hemisphere that sees the sky and `indirect` the light of the surfaces in the other directions. Within the
// indirect radius the slice pass knows which directions are occluded (1 - directional AO) and the light of
// the surfaces there (indirect, normalised irradiance E / pi), so
//     out = C - (1 - directional AO) S + albedo_estimate indirect (+ specular),
// where S is the ambient share of C (albedo x ambient light). Directions not found occluded keep the game's
// ambient light. The occlusion and the light come from the same samples and the same radius, so nothing is
// counted twice: a direction the slice pass finds occluded trades the ambient light for the light of the
// surface there.
//
// ReShade gives the effect colour and depth only, so S and the albedo are estimated from them (each estimator
// was chosen by measurement against the bundled captures' references; README, "The composite"):
// - The ambient level `a`: the luminance of a surface of typical albedo lit by ambient light alone. Two
//   readings of the frame bound it: the sky (for a uniform sky, ambient radiance is the sky's radiance, so a
//   typical surface shows albedo x sky), and the darkest surfaces on screen (a low percentile of surface
//   luminance: ambient-only surfaces, or black where the game has no ambient term). a = min of the two.
// - S = C min(1, a / lum(C)): a pixel no brighter than the ambient level is ambient-lit only; a brighter one
//   owes the rest to direct light.
// - albedo = typical albedo x C / max(lum(C), a_sky): a pixel darker than a typical surface under the sky's
//   light is darker in albedo; a brighter one is lit by more, and its albedo is the typical one in its own
//   chromaticity. Black pixels (no light at all) take the typical albedo.
// "Classic" is the multiply of popular AO effects: C x AO + C x indirect (the frame's colour for the albedo,
// and the occlusion of direct light too).
#ifndef _SSILVB_COMPOSITE_FXH
#define _SSILVB_COMPOSITE_FXH

static const float3 SSILVB_LUMA = float3(0.2126, 0.7152, 0.0722); // Rec. 709

// The frame statistics (the Levels pass) are fractions of a 64 x 32 grid of 4 x 4 taps that fall below a
// ladder of luminance thresholds 2^-11 ... 2^1, one per factor of 2; the LevelsFine pass then divides the octave
// that holds the darkest surfaces' percentile into eighths, so that it is read to a ninth of its value.
static const int SSILVB_LEVELS = 13;
static const float SSILVB_LEVEL_LOG2_MIN = -11.0;
// The percentile of surface luminance taken as the darkest surfaces' level, and the sky fraction below which
// there is no sky to read.
static const float SSILVB_DARK_PERCENTILE = 0.005;
static const float SSILVB_MIN_SKY = 0.005;
// Luminance below which a pixel is unlit (black): its albedo cannot be read from it.
static const float SSILVB_BLACK = 0.002;

float SSILVB_Luminance(float3 c) { return dot(c, SSILVB_LUMA); }

// What the Levels pass writes for one tap: whether it is sky, its luminance, and which thresholds it is below.
// levels: (sky, sky luminance, surface, surface below 2^-11); cdf0..2: surface below 2^-10 ... 2^1.
void SSILVB_LevelsTap(float3 linearColor, bool sky, inout float4 levels, inout float4 cdf0, inout float4 cdf1,
                      inout float4 cdf2)
{
    float l = SSILVB_Luminance(linearColor);
    if (sky)
    {
        levels.xy += float2(1.0, l);
        return;
    }
    levels.z += 1.0;
    float4 t = exp2(SSILVB_LEVEL_LOG2_MIN + float4(1.0, 2.0, 3.0, 4.0));
    levels.w += l < exp2(SSILVB_LEVEL_LOG2_MIN) ? 1.0 : 0.0;
    cdf0 += l < t ? 1.0 : 0.0;
    cdf1 += l < t * 16.0 ? 1.0 : 0.0;
    cdf2 += l < t * 256.0 ? 1.0 : 0.0;
}

// The octave of the ladder that holds the darkest surfaces' percentile, from the coarse statistics (the top
// mip): 0 when it lies at or below the first threshold (the darkest surfaces are black), i in 1..12 when it lies
// between thresholds i - 1 and i, 13 when above the last.
int SSILVB_DarkOctave(float4 levels, float4 cdf0, float4 cdf1, float4 cdf2)
{
    float surface = max(levels.z, 1e-6);
    float f[13] = { levels.w, cdf0.x, cdf0.y, cdf0.z, cdf0.w, cdf1.x, cdf1.y, cdf1.z, cdf1.w,
                    cdf2.x, cdf2.y, cdf2.z, cdf2.w };
    int octave = SSILVB_LEVELS;
    [unroll] for (int i = SSILVB_LEVELS - 1; i >= 0; i--)
        octave = f[i] / surface >= SSILVB_DARK_PERCENTILE ? i : octave;
    return octave;
}

// What the LevelsFine pass writes for one tap: which of the eight fine thresholds of the percentile's octave
// (an eighth of an octave apart, the last one the octave's top) it is below.
void SSILVB_LevelsFineTap(float3 linearColor, bool sky, int octave, inout float4 fine0, inout float4 fine1)
{
    if (sky || octave < 1 || octave >= SSILVB_LEVELS)
        return;
    float l = SSILVB_Luminance(linearColor);
    float4 k = float4(1.0, 2.0, 3.0, 4.0);
    float4 t = exp2(SSILVB_LEVEL_LOG2_MIN + float(octave - 1) + k * 0.125);
    fine0 += l < t ? 1.0 : 0.0;
    fine1 += l < t * 1.41421356 ? 1.0 : 0.0; // k = 5..8: half an octave above
}

// The two ambient levels of the frame from its statistics (means over the frame, the top mips): x, the ambient
// level of the ambient share (min of the sky's and the darkest surfaces'); y, the one albedo is judged against
// (the sky's; the darkest surfaces' where there is no sky). `albedo` is the typical albedo. `reading` 0 takes
// both readings, 1 the sky's alone, 2 the darkest surfaces' alone (each falls back on the other where the
// frame has no sky). The darkest surfaces' level is the percentile interpolated in log2 luminance between the
// fine thresholds (an eighth of an octave apart) that bracket it.
float2 SSILVB_AmbientLevels(float4 levels, float4 cdf0, float4 cdf1, float4 cdf2, float4 fine0, float4 fine1,
                            float albedo, int reading)
{
    float surface = max(levels.z, 1e-6);
    int octave = SSILVB_DarkOctave(levels, cdf0, cdf1, cdf2);
    float dark = octave == 0 ? 0.0 : exp2(SSILVB_LEVEL_LOG2_MIN + float(SSILVB_LEVELS - 1));
    if (octave >= 1 && octave < SSILVB_LEVELS)
    {
        float coarse[13] = { levels.w, cdf0.x, cdf0.y, cdf0.z, cdf0.w, cdf1.x, cdf1.y, cdf1.z, cdf1.w,
                             cdf2.x, cdf2.y, cdf2.z, cdf2.w };
        float f[9] = { coarse[octave - 1], fine0.x, fine0.y, fine0.z, fine0.w, fine1.x, fine1.y, fine1.z, fine1.w };
        bool found = false;
        [unroll] for (int k = 1; k < 9; k++)
        {
            float lo = f[k - 1] / surface, hi = f[k] / surface;
            if (!found && hi >= SSILVB_DARK_PERCENTILE)
            {
                float u = saturate((SSILVB_DARK_PERCENTILE - lo) / max(hi - lo, 1e-6));
                dark = exp2(SSILVB_LEVEL_LOG2_MIN + float(octave - 1) + (float(k - 1) + u) * 0.125);
                found = true;
            }
        }
    }
    if (levels.x < SSILVB_MIN_SKY || reading == 2)
        return float2(dark, dark);
    float sky = albedo * levels.y / levels.x;
    return float2(reading == 1 ? sky : min(dark, sky), sky);
}

// The ambient share of the presented colour C (linear) at ambient level `level`.
float3 SSILVB_AmbientShare(float3 C, float level)
{
    return C * min(1.0, level / max(SSILVB_Luminance(C), 1e-8));
}

// The albedo estimate of a pixel of presented colour C (linear), judged against ambient level `level`.
float3 SSILVB_AlbedoEstimate(float3 C, float level, float albedo)
{
    float l = SSILVB_Luminance(C);
    float3 a = albedo * C / max(max(l, level), 1e-8);
    return saturate(lerp(a, albedo, saturate(1.0 - l / SSILVB_BLACK)));
}

// The accurate composite of the model above, in linear light: presented colour C, the unoccluded share of the
// ambient light per channel (directional AO), the ambient share S, the albedo and the indirect light.
float3 SSILVB_CompositeAccurate(float3 C, float3 visibility, float3 share, float3 albedo, float3 indirect,
                                float occlusionStrength, float indirectStrength)
{
    return C - occlusionStrength * (1.0 - visibility) * share + indirectStrength * albedo * indirect;
}

// The classic composite: the frame times the AO, plus the bounce tinted by the frame's colour.
float3 SSILVB_CompositeClassic(float3 C, float3 visibility, float3 indirect, float occlusionStrength,
                               float indirectStrength)
{
    return C * lerp(1.0, visibility, occlusionStrength) + indirectStrength * C * indirect;
}

#endif // _SSILVB_COMPOSITE_FXH
