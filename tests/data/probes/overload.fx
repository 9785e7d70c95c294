// Probe: a user overload of an intrinsic (lerp with a fourth argument). Out = lerp(0, 2, 0.5) * 0.5 = 0.5.
#include "ReShade.fxh"
float lerp(float a, float b, float t, float k) { return lerp(a, b, t) * k; }
texture Out { Width = 4; Height = 4; Format = R32F; };
float PS(float4 vpos : SV_Position) : SV_Target { return lerp(0.0, 2.0, 0.5, 0.5); }
technique Overload { pass { VertexShader = PostProcessVS; PixelShader = PS; RenderTarget = Out; } }
