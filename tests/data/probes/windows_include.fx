// Probe: a Windows include path (#include "win\value.fxh"). Out = WinValue = 0.375.
#include "ReShade.fxh"
#include "win\value.fxh"
texture Out { Width = 4; Height = 4; Format = R32F; };
float PS(float4 vpos : SV_Position) : SV_Target { return WinValue; }
technique WindowsInclude { pass { VertexShader = PostProcessVS; PixelShader = PS; RenderTarget = Out; } }
