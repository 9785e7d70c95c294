// The accurate composite of SSILVB/Composite.fxh fed with a capture's own references instead of the slice
// pass's estimates (tests/shaders/test_composite.py writes them next to this file): the ambient share the game
// presented, the true visibility of that ambient light, the albedo and the indirect light. If the compositing
// model is right, this reproduces the reference frame.
#include "SSILVB/Color.fxh"
#include "SSILVB/Composite.fxh"

texture OracleColorTex : COLOR;
texture OracleShareTex < source = "oracle_share.exr"; > { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RGBA32F; };
texture OracleVisibilityTex < source = "oracle_visibility.exr"; > { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RGBA32F; };
texture OracleAlbedoTex < source = "oracle_albedo.exr"; > { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RGBA32F; };
texture OracleIndirectTex < source = "oracle_indirect.exr"; > { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RGBA32F; };
sampler sOracleColorTex { Texture = OracleColorTex; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sOracleShareTex { Texture = OracleShareTex; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sOracleVisibilityTex { Texture = OracleVisibilityTex; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sOracleAlbedoTex { Texture = OracleAlbedoTex; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sOracleIndirectTex { Texture = OracleIndirectTex; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };

void Oracle_VS(in uint id : SV_VertexID, out float4 position : SV_Position, out float2 uv : TEXCOORD0)
{
    uv = float2(id == 2 ? 2.0 : 0.0, id == 1 ? 2.0 : 0.0);
    position = float4(uv * float2(2.0, -2.0) + float2(-1.0, 1.0), 0.0, 1.0);
}

float4 PS_Oracle(float4 vpos : SV_Position, float2 uv : TEXCOORD0) : SV_Target
{
    float3 C = SSILVB_ToLinear(tex2Dlod(sOracleColorTex, float4(uv, 0.0, 0.0)).rgb);
    float3 outLin = SSILVB_CompositeAccurate(C, tex2Dlod(sOracleVisibilityTex, float4(uv, 0.0, 0.0)).rgb,
        tex2Dlod(sOracleShareTex, float4(uv, 0.0, 0.0)).rgb, tex2Dlod(sOracleAlbedoTex, float4(uv, 0.0, 0.0)).rgb,
        tex2Dlod(sOracleIndirectTex, float4(uv, 0.0, 0.0)).rgb, 1.0, 1.0);
    return float4(SSILVB_FromLinear(outLin), 1.0);
}

technique CompositeOracle
{
    pass Oracle { VertexShader = Oracle_VS; PixelShader = PS_Oracle; }
}
