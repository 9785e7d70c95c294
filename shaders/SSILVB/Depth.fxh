// SSILVB/Depth.fxh: from the game's raw depth buffer to view-space positions.
//
// Honours every global depth setting a ReShade user sets per game (the RESHADE_DEPTH_* macros of
// ReShade.fxh, crosire/reshade-shaders, CC0), with the same defaults and in the same order, so a user's
// existing settings work unchanged. This header does not include ReShade.fxh: vkBasalt ships none.
//
// View space here: x right, y up, z forward (distance along the view axis, > 0 in front of the camera),
// in the unit of SSILVB_NearPlane (metres when that is set to the game's near plane in metres).
#ifndef _SSILVB_DEPTH_FXH
#define _SSILVB_DEPTH_FXH

#ifndef RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN
  #define RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN 0
#endif
#ifndef RESHADE_DEPTH_INPUT_IS_MIRRORED
  #define RESHADE_DEPTH_INPUT_IS_MIRRORED 0
#endif
#ifndef RESHADE_DEPTH_INPUT_IS_REVERSED
  #define RESHADE_DEPTH_INPUT_IS_REVERSED 1
#endif
#ifndef RESHADE_DEPTH_INPUT_IS_LOGARITHMIC
  #define RESHADE_DEPTH_INPUT_IS_LOGARITHMIC 0
#endif
#ifndef RESHADE_DEPTH_MULTIPLIER
  #define RESHADE_DEPTH_MULTIPLIER 1
#endif
#ifndef RESHADE_DEPTH_LINEARIZATION_FAR_PLANE
  #define RESHADE_DEPTH_LINEARIZATION_FAR_PLANE 1000.0
#endif
#ifndef RESHADE_DEPTH_INPUT_X_SCALE
  #define RESHADE_DEPTH_INPUT_X_SCALE 1
#endif
#ifndef RESHADE_DEPTH_INPUT_Y_SCALE
  #define RESHADE_DEPTH_INPUT_Y_SCALE 1
#endif
#ifndef RESHADE_DEPTH_INPUT_X_OFFSET
  #define RESHADE_DEPTH_INPUT_X_OFFSET 0
#endif
#ifndef RESHADE_DEPTH_INPUT_Y_OFFSET
  #define RESHADE_DEPTH_INPUT_Y_OFFSET 0
#endif
#ifndef RESHADE_DEPTH_INPUT_X_PIXEL_OFFSET
  #define RESHADE_DEPTH_INPUT_X_PIXEL_OFFSET 0
#endif
#ifndef RESHADE_DEPTH_INPUT_Y_PIXEL_OFFSET
  #define RESHADE_DEPTH_INPUT_Y_PIXEL_OFFSET 0
#endif

// Where to read the depth buffer for screen coordinate `uv` (ReShade.fxh's order: flips, scale, offset).
float2 SSILVB_DepthUV(float2 uv)
{
#if RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN
    uv.y = 1.0 - uv.y;
#endif
#if RESHADE_DEPTH_INPUT_IS_MIRRORED
    uv.x = 1.0 - uv.x;
#endif
    uv.x /= RESHADE_DEPTH_INPUT_X_SCALE;
    uv.y /= RESHADE_DEPTH_INPUT_Y_SCALE;
#if RESHADE_DEPTH_INPUT_X_PIXEL_OFFSET
    uv.x -= RESHADE_DEPTH_INPUT_X_PIXEL_OFFSET * BUFFER_RCP_WIDTH;
#else
    uv.x -= RESHADE_DEPTH_INPUT_X_OFFSET / 2.000000001;
#endif
#if RESHADE_DEPTH_INPUT_Y_PIXEL_OFFSET
    uv.y += RESHADE_DEPTH_INPUT_Y_PIXEL_OFFSET * BUFFER_RCP_HEIGHT;
#else
    uv.y += RESHADE_DEPTH_INPUT_Y_OFFSET / 2.000000001;
#endif
    return uv;
}

// ReShade's normalised linear depth, (z - n) / (f - n) in [0, 1], from a raw depth value.
float SSILVB_LinearizeDepth(float raw)
{
    float d = raw * RESHADE_DEPTH_MULTIPLIER;
#if RESHADE_DEPTH_INPUT_IS_LOGARITHMIC
    // ReShade's (exp(d * ln(1.01)) - 1) / 0.01, with exp(x) - 1 as a series: x <= ln(1.01) < 0.01, so four
    // terms are exact to float precision, where exp(x) - 1 would cancel away five digits.
    float x = d * 0.00995033085;
    d = x * (1.0 + x * (0.5 + x * (0.16666667 + x * 0.041666667))) * 100.0;
#endif
#if RESHADE_DEPTH_INPUT_IS_REVERSED
    d = 1.0 - d;
#endif
    // ReShade's d / (F - d * (F - 1)), written as d / (d + F * (1 - d)): 1 - d is exact for d >= 0.5, so far
    // depths keep their precision instead of cancelling in F - d * (F - 1).
    const float F = RESHADE_DEPTH_LINEARIZATION_FAR_PLANE;
    return d / (d + F * (1.0 - d));
}

// Linear depth at or beyond which a pixel is sky or far plane. Tolerant on purpose: a filtered D24 far
// plane reads 0.99999994, not 1, and reversed and infinite-far buffers end at 0.
static const float SSILVB_SKY_LINEAR_DEPTH = 0.999;

// ReShade's linear depth, with anything outside [0, 1] (NaN, negative, beyond the far plane) taken as sky.
float SSILVB_SanitizedLinearDepth(float raw)
{
    float lin = SSILVB_LinearizeDepth(raw);
    return (lin >= 0.0 && lin <= 1.0) ? lin : 1.0;
}

// View-space z from ReShade's linear depth. ReShade's linearisation assumes a near plane at 1 and a far
// plane at F, so z / near = lin * (F - 1) + 1: exact when F is the game's far / near ratio.
float SSILVB_ViewZ(float lin, float nearPlane)
{
    return nearPlane * (lin * (RESHADE_DEPTH_LINEARIZATION_FAR_PLANE - 1.0) + 1.0);
}

// Whether view depth z (from SSILVB_ViewZ) is sky or far plane.
bool SSILVB_IsSky(float z, float nearPlane)
{
    return !(z < SSILVB_ViewZ(SSILVB_SKY_LINEAR_DEPTH, nearPlane));
}

// The vertical field of view, in degrees, from the one a game shows: 0 vertical; horizontal at 1 this screen's
// aspect, 2 4:3, 3 16:9 (Hor+ games keep the vertical FOV of such a reference aspect): tan(v/2) = tan(h/2) / aspect.
float SSILVB_VerticalFov(float fovDegrees, int input)
{
    if (input == 0)
        return fovDegrees;
    float aspect = input == 2 ? 4.0 / 3.0 : (input == 3 ? 16.0 / 9.0 : BUFFER_WIDTH * BUFFER_RCP_HEIGHT);
    return degrees(2.0 * atan(tan(radians(fovDegrees) * 0.5) / aspect));
}

// tan(fov / 2) along x and y, from the vertical field of view in degrees and the aspect ratio.
float2 SSILVB_TanHalfFov(float fovYDegrees)
{
    float t = tan(radians(fovYDegrees) * 0.5);
    return float2(t * BUFFER_WIDTH * BUFFER_RCP_HEIGHT, t);
}

// View-space position of screen coordinate `uv` (0,0 top left) at view depth `z`.
float3 SSILVB_ViewPosition(float2 uv, float z, float2 tanHalfFov)
{
    return float3((uv.x * 2.0 - 1.0) * tanHalfFov.x, (1.0 - uv.y * 2.0) * tanHalfFov.y, 1.0) * z;
}

#endif // _SSILVB_DEPTH_FXH
