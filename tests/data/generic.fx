// A small effect that exercises the harness's FX subset: it has nothing to do with SSILVB.
uniform float3 Tint < ui_type = "color"; > = float3(0.25, 0.5, 0.75);
uniform float Gain < ui_type = "slider"; ui_min = 0.0; ui_max = 4.0; > = 2.0;
uniform int Mode < ui_type = "combo"; ui_items = "Plain\0Fetch\0"; > = 0;
uniform bool Flag = true;
uniform float2 Offset = { 0.125, -0.5 };
uniform int Frame < source = "framecount"; >;

texture BackBuffer : COLOR;
texture Depth : DEPTH;
texture Gradient { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = R32F; MipLevels = 4; };
texture Pair { Width = BUFFER_WIDTH / 2; Height = BUFFER_HEIGHT / 2; Format = RG16F; };
texture Bytes { Width = BUFFER_WIDTH / 2; Height = BUFFER_HEIGHT / 2; Format = RGBA8; };
texture Accum { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RGBA16F; };

sampler sBackBuffer { Texture = BackBuffer; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sDepth { Texture = Depth; MagFilter = POINT; MinFilter = POINT; };
sampler sGradient { Texture = Gradient; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
sampler sPair { Texture = Pair; MagFilter = POINT; MinFilter = POINT; };

void VS(in uint id : SV_VertexID, out float4 pos : SV_Position, out float2 uv : TEXCOORD)
{
    uv = float2(id == 2 ? 2.0 : 0.0, id == 1 ? 2.0 : 0.0);
    pos = float4(uv * float2(2.0, -2.0) + float2(-1.0, 1.0), 0.0, 1.0);
}

// x coordinate of the pixel centre: mip 1 of this averages pairs of columns.
float PS_Gradient(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target { return vpos.x; }

void PS_Pair(float4 vpos : SV_Position, float2 uv : TEXCOORD, out float2 a : SV_Target0, out float4 b : SV_Target1)
{
    a = float2(uv.x, tex2Dlod(sDepth, float4(uv - 0.5 * float2(BUFFER_RCP_WIDTH, BUFFER_RCP_HEIGHT), 0, 0)).x);
    b = float4(Tint, Gain / 4.0);
}

// Additive blending onto a cleared target.
float4 PS_Accum(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target { return float4(0.25, Offset, Flag ? 1.0 : 0.0); }

float4 PS_Show(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    if (Mode == 1)
    {
        int2 size = tex2Dsize(sGradient, 1);
        return float4(tex2Dfetch(sGradient, int2(vpos.xy) / 2, 1).x, size, Frame);
    }
    return tex2D(sBackBuffer, uv) * Gain;
}

// Reads the back buffer that the previous pass wrote.
float4 PS_Half(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target { return tex2D(sBackBuffer, uv) * 0.5; }

technique Generic
{
    pass Gradient { VertexShader = VS; PixelShader = PS_Gradient; RenderTarget = Gradient; }
    pass Pair { VertexShader = VS; PixelShader = PS_Pair; RenderTarget0 = Pair; RenderTarget1 = Bytes; }
    pass Accum1 { VertexShader = VS; PixelShader = PS_Accum; RenderTarget = Accum; ClearRenderTargets = true;
                  BlendEnable = true; SrcBlend = ONE; DestBlend = ONE; }
    pass Accum2 { VertexShader = VS; PixelShader = PS_Accum; RenderTarget = Accum;
                  BlendEnable = true; SrcBlend = ONE; DestBlend = ONE; }
    pass Show { VertexShader = VS; PixelShader = PS_Show; }
    pass Half { VertexShader = VS; PixelShader = PS_Half; }
}
