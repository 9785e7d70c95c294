// Probe: a second DEPTH texture is the same depth buffer as ReShade.fxh's: Out.r through it, Out.g through
// ReShade::DepthBuffer (both with ReShade's default LINEAR filtering).
#include "ReShade.fxh"
texture D2 : DEPTH;
sampler sD2 { Texture = D2; };
texture Out { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RG32F; };
float2 PS(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    return float2(tex2D(sD2, uv).x, tex2D(ReShade::DepthBuffer, uv).x);
}
technique SecondDepth { pass { VertexShader = PostProcessVS; PixelShader = PS; RenderTarget = Out; } }
