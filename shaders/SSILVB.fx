// SSILVB: screen-space indirect lighting with a visibility bitmask, for ReShade, GShade and vkBasalt.
//
// Method: O. Therrien, Y. Levesque, G. Gilet, "Screen Space Indirect Lighting with Visibility Bitmask",
// The Visual Computer 2023 (arXiv 2301.11376). This file is the only description of the pipeline: ReShade
// compiles it in a game, and the SSILVB harness compiles the very same file to measure it.
//
// Reads only the game's colour and depth buffers. Honours the global RESHADE_DEPTH_* settings.
//
// Sections: 1 preprocessor settings, 2 UI uniforms, 3 textures and samplers, 4 helpers, 5 pixel shaders,
// 6 technique. Passes are named after what they produce; the same name is used for the entry point
// (PS_<Name>), the render target (SSILVB_<Name>Tex) and the harness's timing row.
//
// Licence: MIT (see LICENSE).

// =============================================================================================================
// 1. Preprocessor settings
// =============================================================================================================
// The global RESHADE_DEPTH_* settings are read in SSILVB/Depth.fxh, with ReShade.fxh's defaults.

#include "SSILVB/Host.fxh"
#include "SSILVB/Depth.fxh"
#include "SSILVB/Normals.fxh"

#if SSILVB_HOST_VERSION < 1 || SSILVB_DEPTH_VERSION < 1 || SSILVB_NORMALS_VERSION < 1
  #error "SSILVB.fx needs newer SSILVB/*.fxh headers: copy the whole SSILVB folder of this release"
#endif

// =============================================================================================================
// 2. UI uniforms
// =============================================================================================================
// `capture = "key"` is not a ReShade annotation (ReShade ignores it): it tells the harness which metadata key
// of a captured frame sets this uniform, so the capture format needs no list of SSILVB's uniforms.

uniform float SSILVB_FovY <
    ui_type = "slider"; ui_min = 5.0; ui_max = 170.0; ui_step = 0.1; ui_units = " deg";
    ui_label = "Vertical field of view";
    ui_tooltip = "The game's vertical field of view. Wrong values bend reconstructed normals and\n"
                 "stretch the sampling radius across the screen.";
    ui_category = "Camera";
    capture = "fov_y_degrees";
> = 60.0;

uniform float SSILVB_NearPlane <
    ui_type = "drag"; ui_min = 0.001; ui_max = 100.0; ui_step = 0.001; ui_units = " m";
    ui_label = "Near plane distance";
    ui_tooltip = "The game's near clip distance. It sets the scale of view space: with it right, and\n"
                 "RESHADE_DEPTH_LINEARIZATION_FAR_PLANE set to far / near, radii are in metres.";
    ui_category = "Camera";
    capture = "near";
> = 0.1;

uniform int SSILVB_DebugView <
    ui_type = "combo";
    ui_items = "Off\0View depth\0Normals\0";
    ui_label = "Debug view";
    ui_tooltip = "View depth: grey, logarithmic from the near plane to 1000 near-plane units.\n"
                 "Normals: view space, x right = red, y up = green, towards the camera = blue.";
    ui_category = "Debug";
> = 0;

// =============================================================================================================
// 3. Textures and samplers
// =============================================================================================================

texture SSILVB_ColorTex : COLOR;
texture SSILVB_DepthTex : DEPTH;
// View-space z in SSILVB_NearPlane units (32-bit: 16-bit depth visibly degrades reconstruction, XeGTAO notes).
texture SSILVB_ViewDepthTex { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = R32F; };
// View-space normal in xyz.
texture SSILVB_NormalsTex { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RGBA16F; };

sampler sSSILVB_ColorTex { Texture = SSILVB_ColorTex; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_DepthTex { Texture = SSILVB_DepthTex; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_ViewDepthTex { Texture = SSILVB_ViewDepthTex; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sSSILVB_NormalsTex { Texture = SSILVB_NormalsTex; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };

// =============================================================================================================
// 4. Helpers
// =============================================================================================================

static const float2 SSILVB_PixelSize = float2(BUFFER_RCP_WIDTH, BUFFER_RCP_HEIGHT);

// Fullscreen triangle; uv (0,0) is the top-left corner of the screen.
void SSILVB_VS(in uint id : SV_VertexID, out float4 position : SV_Position, out float2 uv : TEXCOORD0)
{
    uv = float2(id == 2 ? 2.0 : 0.0, id == 1 ? 2.0 : 0.0);
    position = float4(uv * float2(2.0, -2.0) + float2(-1.0, 1.0), 0.0, 1.0);
}

// View-space position at integer pixel `p`; z = 0 outside the screen (SSILVB_SideError reads that as "no tap").
float3 SSILVB_PositionAt(int2 p, float2 tanHalfFov)
{
    if (p.x < 0 || p.y < 0 || p.x >= BUFFER_WIDTH || p.y >= BUFFER_HEIGHT)
        return 0.0;
    float2 uv = (float2(p) + 0.5) * SSILVB_PixelSize;
    float z = tex2Dlod(sSSILVB_ViewDepthTex, float4(uv, 0.0, 0.0)).x;
    return SSILVB_ViewPosition(uv, z, tanHalfFov);
}

// =============================================================================================================
// 5. Pixel shaders
// =============================================================================================================

// ViewDepth: the game's depth as view-space z.
float PS_ViewDepth(float4 vpos : SV_Position, float2 uv : TEXCOORD0) : SV_Target
{
    float raw = tex2Dlod(sSSILVB_DepthTex, float4(SSILVB_DepthUV(uv), 0.0, 0.0)).x;
    return SSILVB_ViewZ(SSILVB_LinearizeDepth(raw), SSILVB_NearPlane);
}

// Normals: view-space normals reconstructed from ViewDepth.
float4 PS_Normals(float4 vpos : SV_Position, float2 uv : TEXCOORD0) : SV_Target
{
    float2 tanHalfFov = SSILVB_TanHalfFov(SSILVB_FovY);
    int2 p = int2(vpos.xy);
    float3 c = SSILVB_PositionAt(p, tanHalfFov);
    float3 n = SSILVB_NormalFromTaps(c,
        SSILVB_PositionAt(p + int2(-1, 0), tanHalfFov), SSILVB_PositionAt(p + int2(-2, 0), tanHalfFov),
        SSILVB_PositionAt(p + int2( 1, 0), tanHalfFov), SSILVB_PositionAt(p + int2( 2, 0), tanHalfFov),
        SSILVB_PositionAt(p + int2(0, -1), tanHalfFov), SSILVB_PositionAt(p + int2(0, -2), tanHalfFov),
        SSILVB_PositionAt(p + int2(0,  1), tanHalfFov), SSILVB_PositionAt(p + int2(0,  2), tanHalfFov));
    return float4(n, 1.0);
}

// Output: the frame the game presents (debug views replace it).
float4 PS_Output(float4 vpos : SV_Position, float2 uv : TEXCOORD0) : SV_Target
{
    float4 color = tex2Dlod(sSSILVB_ColorTex, float4(uv, 0.0, 0.0));
    if (SSILVB_DebugView == 1)
    {
        float z = tex2Dlod(sSSILVB_ViewDepthTex, float4(uv, 0.0, 0.0)).x / SSILVB_NearPlane;
        return float4((log2(max(z, 1.0)) / log2(1000.0)).xxx, 1.0);
    }
    if (SSILVB_DebugView == 2)
    {
        float3 n = tex2Dlod(sSSILVB_NormalsTex, float4(uv, 0.0, 0.0)).xyz;
        return float4(float3(n.x, n.y, -n.z) * 0.5 + 0.5, 1.0);
    }
    return color;
}

// =============================================================================================================
// 6. Technique
// =============================================================================================================

technique SSILVB <
    ui_label = "SSILVB";
    ui_tooltip = "Screen-space indirect lighting with a visibility bitmask (Therrien, Levesque, Gilet 2023).";
>
{
    pass ViewDepth { VertexShader = SSILVB_VS; PixelShader = PS_ViewDepth; RenderTarget = SSILVB_ViewDepthTex; }
    pass Normals   { VertexShader = SSILVB_VS; PixelShader = PS_Normals;   RenderTarget = SSILVB_NormalsTex; }
    pass Output    { VertexShader = SSILVB_VS; PixelShader = PS_Output; }
}
