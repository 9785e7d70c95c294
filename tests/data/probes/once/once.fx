// Probe: #pragma once. a.fxh and b.fxh are included twice and a.fxh a third time through b.fxh; without the
// pragma their constants would be redefined. Out = OnceA + OnceB = 0.75.
#include "a.fxh"
#include "b.fxh"
#include "b.fxh"
#include "a.fxh"
#include "ReShade.fxh"

texture Out { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = R32F; };

float PS(float4 vpos : SV_Position, float2 uv : TEXCOORD) : SV_Target { return OnceA + OnceB; }

technique Once { pass { VertexShader = PostProcessVS; PixelShader = PS; RenderTarget = Out; } }
