// An effect that breaks the stress invariants on purpose: its final frame is NaN.
texture BackBuffer : COLOR;
sampler sBackBuffer { Texture = BackBuffer; };
void VS(in uint id : SV_VertexID, out float4 pos : SV_Position, out float2 uv : TEXCOORD)
{
    uv = float2(id == 2 ? 2.0 : 0.0, id == 1 ? 2.0 : 0.0);
    pos = float4(uv * float2(2.0, -2.0) + float2(-1.0, 1.0), 0.0, 1.0);
}
float4 PS(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    float zero = tex2D(sBackBuffer, uv).r * 0.0;
    return zero / zero;
}
technique Broken { pass { VertexShader = VS; PixelShader = PS; } }
