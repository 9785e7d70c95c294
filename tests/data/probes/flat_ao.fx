// Probe: a foreign AO effect, for the bench's FILE.fx#ao=Texture.channel mapping. Vis.r holds a constant
// visibility (the uniform Level), Vis.g its occlusion (1 - Level), at half the frame's size; a second technique
// darkens the frame by it.
#include "ReShade.fxh"

uniform float Level < ui_min = 0.0; ui_max = 1.0; > = 0.8;

texture Vis { Width = BUFFER_WIDTH / 2; Height = BUFFER_HEIGHT / 2; Format = RG16F; };
sampler sVis { Texture = Vis; };

float2 PS_Vis(float4 vpos : SV_Position) : SV_Target { return float2(Level, 1.0 - Level); }
float4 PS_Apply(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    return float4(tex2D(ReShade::BackBuffer, uv).rgb * tex2D(sVis, uv).r, 1.0);
}

technique FlatAO { pass { VertexShader = PostProcessVS; PixelShader = PS_Vis; RenderTarget = Vis; } }
technique FlatAOApply
{
    pass { VertexShader = PostProcessVS; PixelShader = PS_Vis; RenderTarget = Vis; }
    pass { VertexShader = PostProcessVS; PixelShader = PS_Apply; }
}
