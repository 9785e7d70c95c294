// Probe: ReShade.fxh's GetLinearizedDepth against SSILVB's own linearisation (SSILVB/Depth.fxh), both reading
// the same depth texel: Out.r = ReShade::GetLinearizedDepth(uv), Out.g = SSILVB's.
#include "ReShade.fxh"
#include "SSILVB/Depth.fxh"

texture Out { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RG32F; };

float2 PS(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    float raw = tex2Dlod(ReShade::DepthBuffer, float4(SSILVB_DepthUV(uv), 0, 0)).x;
    return float2(ReShade::GetLinearizedDepth(uv), SSILVB_LinearizeDepth(raw));
}

technique Depth { pass { VertexShader = PostProcessVS; PixelShader = PS; RenderTarget = Out; } }
