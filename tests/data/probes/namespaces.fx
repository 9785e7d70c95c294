// Probe: namespaces (ReShade.fxh's, nested ones, qualified and unqualified references, a uniform after them).
// Out.r = Probe::Scale(Gain) = Gain * 0.5, Out.g = Probe::Inner::Q() = 0.25, Out.b = the back buffer's red
// through ReShade::BackBuffer, Out.a = Gain (the uniform declared after the namespaces still reads its value).
#include "ReShade.fxh"
#include "ReShadeUI.fxh"

namespace Probe
{
    static const float Half = 0.5;
    float Scale(float x) { return x * Half; }
    namespace Inner
    {
        static const float Quarter = Half * 0.5;
        float Q() { return Quarter; }
    }
}

uniform float Gain < __UNIFORM_SLIDER_FLOAT1 ui_min = 0.0; ui_max = 4.0; > = 3.0;

texture Out { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = RGBA32F; };

float4 PS(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target
{
    return float4(Probe::Scale(Gain), Probe::Inner::Q(), tex2D(ReShade::BackBuffer, uv).r, ::Gain);
}

technique Namespaces { pass { VertexShader = PostProcessVS; PixelShader = PS; RenderTarget = Out; } }
