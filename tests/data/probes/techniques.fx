// Probe: several techniques. Halve halves the frame and writes 0.125 into Shared; AddShared adds Shared to the
// frame it is given. ReShade's list with both enabled: colour / 2 + 0.125; AddShared alone: the colour (Shared
// never written: 0).
#include "ReShade.fxh"

texture Shared { Width = 1; Height = 1; Format = R32F; };
sampler sShared { Texture = Shared; };

float4 PS_Halve(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    return float4(tex2D(ReShade::BackBuffer, uv).rgb * 0.5, 1.0);
}
float PS_Write(float4 vpos : SV_Position) : SV_Target { return 0.125; }
float4 PS_Add(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    return float4(tex2D(ReShade::BackBuffer, uv).rgb + tex2Dfetch(sShared, int2(0, 0)).r, 1.0);
}

technique Halve
{
    pass { VertexShader = PostProcessVS; PixelShader = PS_Halve; }
    pass { VertexShader = PostProcessVS; PixelShader = PS_Write; RenderTarget = Shared; }
}
technique AddShared { pass { VertexShader = PostProcessVS; PixelShader = PS_Add; } }
