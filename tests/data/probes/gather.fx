// Probe: tex2Dgather and tex2DgatherR..A, against four fetches. Src is a 4 x 4 ramp (value x + 4 y + 1 in red,
// ten times that in green). Out pixel x of row 0 gathers red around texel corner (x + 1, 1) with CLAMP,
// row 1 green with WRAP at the right edge, row 2 red with an offset, row 3 through tex2Dgather(s, uv, 1).
#include "ReShade.fxh"

texture Src { Width = 4; Height = 4; Format = RGBA32F; };
sampler sClamp { Texture = Src; };
sampler sWrap { Texture = Src; AddressU = WRAP; AddressV = WRAP; };
texture Out { Width = 4; Height = 4; Format = RGBA32F; };

float4 PS_Src(float4 vpos : SV_Position) : SV_Target
{
    float v = floor(vpos.x) + 4.0 * floor(vpos.y) + 1.0;
    return float4(v, 10.0 * v, 0.0, 1.0);
}

float4 PS(float4 vpos : SV_Position) : SV_Target
{
    int2 p = int2(vpos.xy);
    float2 corner = float2(p.x + 1, 1) / 4.0;  // the corner between texels (x, 0)..(x + 1, 1)
    if (p.y == 0) return tex2DgatherR(sClamp, corner);
    if (p.y == 1) return tex2DgatherG(sWrap, float2(1.0, 0.5));
    if (p.y == 2) return tex2DgatherR(sClamp, corner, int2(-1, 0));
    return tex2Dgather(sClamp, corner, 1);
}

technique Gather
{
    pass { VertexShader = PostProcessVS; PixelShader = PS_Src; RenderTarget = Src; }
    pass { VertexShader = PostProcessVS; PixelShader = PS; RenderTarget = Out; }
}
