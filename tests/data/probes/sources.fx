// Probe: the uniform sources the runtime feeds, and a render target that accumulates over frames.
// Values: pixel 0 (frametime, framecount, timer, date.w), pixel 1 (random, pingpong.x, pingpong.y,
// bufready_depth), pixel 2 (key, mousepoint.x, mousepoint.y, date.x). Accum gains 1 per frame (additive blend).
#include "ReShade.fxh"

uniform float FrameTime < source = "frametime"; >;
uniform int FrameCount < source = "framecount"; >;
uniform float Timer < source = "timer"; >;
uniform float4 Date < source = "date"; >;
uniform int Random < source = "random"; min = 10; max = 20; >;
uniform float2 PingPong < source = "pingpong"; min = 0.0; max = 1.0; step = float2(6.0, 6.0); >;
uniform bool DepthReady < source = "bufready_depth"; >;
uniform bool Space < source = "key"; keycode = 32; mode = "toggle"; >;
uniform float2 Mouse < source = "mousepoint"; >;

texture Values { Width = 3; Height = 1; Format = RGBA32F; };
texture Accum { Width = 1; Height = 1; Format = R32F; };

float4 PS_Values(float4 vpos : SV_Position) : SV_Target
{
    int x = int(vpos.x);
    if (x == 0) return float4(FrameTime, FrameCount, Timer, Date.w);
    if (x == 1) return float4(Random, PingPong.x, PingPong.y, DepthReady ? 1.0 : 0.0);
    return float4(Space ? 1.0 : 0.0, Mouse.x, Mouse.y, Date.x);
}

float PS_Accum(float4 vpos : SV_Position) : SV_Target { return 1.0; }

technique Sources
{
    pass { VertexShader = PostProcessVS; PixelShader = PS_Values; RenderTarget = Values; }
    pass { VertexShader = PostProcessVS; PixelShader = PS_Accum; RenderTarget = Accum;
           BlendEnable = true; SrcBlend = ONE; DestBlend = ONE; }
}
