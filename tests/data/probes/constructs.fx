// Probe: constructs community effects use. A Windows include path; a texture sized by a float expression and one
// by a static const; a user overload of an intrinsic; a second DEPTH texture (the same depth buffer as the first).
// Out (16 x 8 at a 32 x 18 frame): r = WinValue (0.375), g = lerp's overload (0.5), b = depth through D2,
// a = depth through ReShade::DepthBuffer. Small: 4 x 4, sized by SMALL.
#include "ReShade.fxh"
#include "win\value.fxh"

static const int SMALL = 4;
texture Out { Width = BUFFER_WIDTH * 0.5; Height = BUFFER_HEIGHT / 2.25; Format = RGBA32F; };
texture Small { Width = SMALL; Height = SMALL; Format = R32F; };
texture D2 : DEPTH;
sampler sD2 { Texture = D2; };

float lerp(float a, float b, float t, float k) { return lerp(a, b, t) * k; }

float4 PS(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    return float4(WinValue, lerp(0.0, 2.0, 0.5, 0.5), tex2D(sD2, uv).x, tex2D(ReShade::DepthBuffer, uv).x);
}
float PS_Small(float4 vpos : SV_Position) : SV_Target { return 1.0; }

technique Constructs
{
    pass { VertexShader = PostProcessVS; PixelShader = PS; RenderTarget = Out; }
    pass { VertexShader = PostProcessVS; PixelShader = PS_Small; RenderTarget = Small; }
}
