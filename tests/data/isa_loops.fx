// Probe effect for `ssilvb isa`: loops of known shape, so that the loop finder can be checked against what the
// source says. It has nothing to do with SSILVB.
uniform int Count = 4;
uniform int Rows = 3;

texture Depth : DEPTH;
sampler sDepth { Texture = Depth; MagFilter = POINT; MinFilter = POINT; };

void VS(in uint id : SV_VertexID, out float4 pos : SV_Position, out float2 uv : TEXCOORD)
{
    uv = float2(id == 2 ? 2.0 : 0.0, id == 1 ? 2.0 : 0.0);
    pos = float4(uv * float2(2.0, -2.0) + float2(-1.0, 1.0), 0.0, 1.0);
}

// One loop, one texture read per iteration.
float4 PS_Single(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    float acc = 0.0;
    [loop] for (int i = 0; i < Count; i++)
        acc += tex2Dlod(sDepth, float4(uv + float(i) * 0.01, 0.0, 0.0)).x;
    return acc;
}

// Two nested loops: the read is in the inner one; the outer one does a square root of its own.
float4 PS_Nested(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    float acc = 0.0;
    [loop] for (int r = 0; r < Rows; r++)
    {
        float row = 0.0;
        [loop] for (int i = 0; i < Count; i++)
            row += tex2Dlod(sDepth, float4(uv + float2(i, r) * 0.01, 0.0, 0.0)).x;
        acc += sqrt(abs(row));
    }
    return acc;
}

// No loop at all.
float4 PS_Straight(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    return tex2Dlod(sDepth, float4(uv, 0.0, 0.0)).x;
}

technique Loops
{
    pass Single { VertexShader = VS; PixelShader = PS_Single; }
    pass Nested { VertexShader = VS; PixelShader = PS_Nested; }
    pass Straight { VertexShader = VS; PixelShader = PS_Straight; }
}
