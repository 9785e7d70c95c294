// ReShade.fxh for the SSILVB harness: the public interface of ReShade's own header (crosire/reshade-shaders),
// written for this project so that community effects compile and run in the harness. Effects include it as
// "ReShade.fxh"; the harness finds it after the effect's own folder and the --include folders, so a real
// ReShade installation's copy wins where there is one. It is not part of the SSILVB package.
//
// What it provides, as effects use it:
//   BUFFER_PIXEL_SIZE, BUFFER_SCREEN_SIZE, BUFFER_ASPECT_RATIO
//   the RESHADE_DEPTH_* settings with ReShade's defaults (the user's global ones override them)
//   ReShade::BackBuffer, ReShade::DepthBuffer (samplers), ReShade::BackBufferTex, ReShade::DepthBufferTex
//   ReShade::AspectRatio, ::PixelSize, ::ScreenSize and GetAspectRatio(), GetPixelSize(), GetScreenSize()
//   ReShade::GetLinearizedDepth(texcoord): linear depth in [0, 1] (0 at the near plane, 1 at the far plane)
//   PostProcessVS: the full-screen triangle vertex shader
#pragma once

#define BUFFER_PIXEL_SIZE float2(BUFFER_RCP_WIDTH, BUFFER_RCP_HEIGHT)
#define BUFFER_SCREEN_SIZE float2(BUFFER_WIDTH, BUFFER_HEIGHT)
#define BUFFER_ASPECT_RATIO (BUFFER_WIDTH * BUFFER_RCP_HEIGHT)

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

namespace ReShade
{
    static const float AspectRatio = BUFFER_WIDTH * BUFFER_RCP_HEIGHT;
    static const float2 PixelSize = float2(BUFFER_RCP_WIDTH, BUFFER_RCP_HEIGHT);
    static const float2 ScreenSize = float2(BUFFER_WIDTH, BUFFER_HEIGHT);

    float GetAspectRatio() { return BUFFER_WIDTH * BUFFER_RCP_HEIGHT; }
    float2 GetPixelSize() { return float2(BUFFER_RCP_WIDTH, BUFFER_RCP_HEIGHT); }
    float2 GetScreenSize() { return float2(BUFFER_WIDTH, BUFFER_HEIGHT); }

    texture BackBufferTex : COLOR;
    texture DepthBufferTex : DEPTH;

    sampler BackBuffer { Texture = BackBufferTex; };
    sampler DepthBuffer { Texture = DepthBufferTex; };

    // ReShade's linearisation, step for step: the flips, scale and offset of the lookup, the multiplier, the
    // logarithmic curve (d = (exp(d ln(1 + C)) - 1) / C with C = 0.01), reversal, then
    // d / (F - d (F - 1)) for a near plane at 1 and the far plane F. Two steps are written so that float32
    // keeps the digits ReShade's literal form loses (same values in exact arithmetic): exp(x) - 1 as a
    // series (x <= ln 1.01, so four terms are exact to float precision) and d / (d + F (1 - d)).
    float GetLinearizedDepth(float2 texcoord)
    {
#if RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN
        texcoord.y = 1.0 - texcoord.y;
#endif
#if RESHADE_DEPTH_INPUT_IS_MIRRORED
        texcoord.x = 1.0 - texcoord.x;
#endif
        texcoord.x /= RESHADE_DEPTH_INPUT_X_SCALE;
        texcoord.y /= RESHADE_DEPTH_INPUT_Y_SCALE;
#if RESHADE_DEPTH_INPUT_X_PIXEL_OFFSET
        texcoord.x -= RESHADE_DEPTH_INPUT_X_PIXEL_OFFSET * BUFFER_RCP_WIDTH;
#else
        texcoord.x -= RESHADE_DEPTH_INPUT_X_OFFSET / 2.000000001;
#endif
#if RESHADE_DEPTH_INPUT_Y_PIXEL_OFFSET
        texcoord.y += RESHADE_DEPTH_INPUT_Y_PIXEL_OFFSET * BUFFER_RCP_HEIGHT;
#else
        texcoord.y += RESHADE_DEPTH_INPUT_Y_OFFSET / 2.000000001;
#endif
        float depth = tex2Dlod(DepthBuffer, float4(texcoord, 0, 0)).x * RESHADE_DEPTH_MULTIPLIER;
#if RESHADE_DEPTH_INPUT_IS_LOGARITHMIC
        float x = depth * 0.00995033085;  // ln(1.01)
        depth = x * (1.0 + x * (0.5 + x * (0.16666667 + x * 0.041666667))) * 100.0;
#endif
#if RESHADE_DEPTH_INPUT_IS_REVERSED
        depth = 1.0 - depth;
#endif
        const float F = RESHADE_DEPTH_LINEARIZATION_FAR_PLANE;
        return depth / (depth + F * (1.0 - depth));
    }
}

// The full-screen triangle: vertices 0, 1, 2 cover the screen, texcoord (0, 0) at the top left.
void PostProcessVS(in uint id : SV_VertexID, out float4 position : SV_Position, out float2 texcoord : TEXCOORD)
{
    texcoord.x = (id == 2) ? 2.0 : 0.0;
    texcoord.y = (id == 1) ? 2.0 : 0.0;
    position = float4(texcoord * float2(2.0, -2.0) + float2(-1.0, 1.0), 0.0, 1.0);
}
