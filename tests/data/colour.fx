// The effect's colour and host headers on their own: the back buffer decoded to linear light (Decoded), encoded
// back to the back buffer, and what the headers decided (Macros: _SSILVB_HOST_MODERN, SSILVB_COLOR_SPACE).
#include "SSILVB/Host.fxh"
#include "SSILVB/Color.fxh"

texture BackBuffer : COLOR;
sampler sBackBuffer { Texture = BackBuffer; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
texture Decoded { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RGBA32F; };
sampler sDecoded { Texture = Decoded; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
texture Macros { Width = 1; Height = 1; Format = RGBA32F; };

void VS(in uint id : SV_VertexID, out float4 pos : SV_Position, out float2 uv : TEXCOORD)
{
    uv = float2(id == 2 ? 2.0 : 0.0, id == 1 ? 2.0 : 0.0);
    pos = float4(uv * float2(2.0, -2.0) + float2(-1.0, 1.0), 0.0, 1.0);
}

float4 PS_Decode(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    return float4(SSILVB_ToLinear(tex2Dfetch(sBackBuffer, int2(vpos.xy), 0).rgb), 1.0);
}

float4 PS_Encode(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    return float4(SSILVB_FromLinear(tex2Dfetch(sDecoded, int2(vpos.xy), 0).rgb), 1.0);
}

float4 PS_Macros(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    return float4(_SSILVB_HOST_MODERN, SSILVB_COLOR_SPACE, SSILVB_CountBits(0xF0F0u), 0.0);
}

technique Colour
{
    pass Decode { VertexShader = VS; PixelShader = PS_Decode; RenderTarget = Decoded; }
    pass Encode { VertexShader = VS; PixelShader = PS_Encode; }
    pass Macros { VertexShader = VS; PixelShader = PS_Macros; RenderTarget = Macros; }
}
