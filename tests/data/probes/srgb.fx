// Probe: SRGBTexture and SRGBWriteEnable. Enc (8-bit) is written 0.5 through SRGBWriteEnable, so it stores
// encode(0.5) = 0.7354; read plainly it gives that, through SRGBTexture 0.5 again. Out.b: the back buffer
// through SRGBTexture (the frame's linear red). The last pass writes the decoded frame back with
// SRGBWriteEnable: the frame comes out as it went in.
#include "ReShade.fxh"

texture Enc { Width = 4; Height = 4; Format = RGBA8; };
sampler sEncPlain { Texture = Enc; };
sampler sEncSrgb { Texture = Enc; SRGBTexture = true; };
sampler sColorSrgb { Texture = ReShade::BackBufferTex; SRGBTexture = true; MagFilter = POINT; MinFilter = POINT; };
texture Out { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RGBA32F; };

float4 PS_Enc(float4 vpos : SV_Position) : SV_Target { return float4(0.5, 0.5, 0.5, 1.0); }
float4 PS_Out(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    return float4(tex2D(sEncPlain, 0.5).r, tex2D(sEncSrgb, 0.5).r, tex2D(sColorSrgb, uv).r,
                  tex2Dfetch(sColorSrgb, int2(vpos.xy)).g);
}
float4 PS_Back(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target { return tex2D(sColorSrgb, uv); }

technique Srgb
{
    pass { VertexShader = PostProcessVS; PixelShader = PS_Enc; RenderTarget = Enc; SRGBWriteEnable = true; }
    pass { VertexShader = PostProcessVS; PixelShader = PS_Out; RenderTarget = Out; }
    pass { VertexShader = PostProcessVS; PixelShader = PS_Back; SRGBWriteEnable = true; }
}
