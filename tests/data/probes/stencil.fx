// Probe: the stencil buffer. Pass 0 writes 1 into the stencil (REPLACE) where the pixel is in the left half
// (it discards the right half), pass 1 draws 1.0 into Out only where the stencil EQUALs 1, pass 2 adds 0.25
// where it is NOT EQUAL to 1. Out: 1.0 on the left half, 0.25 on the right.
#include "ReShade.fxh"

texture Out { Width = BUFFER_WIDTH; Height = BUFFER_HEIGHT; Format = R32F; };

float4 PS_Mark(float4 vpos : SV_Position) : SV_Target
{
    if (vpos.x >= BUFFER_WIDTH / 2) discard;
    return 0.0;
}
float PS_One(float4 vpos : SV_Position) : SV_Target { return 1.0; }
float PS_Quarter(float4 vpos : SV_Position) : SV_Target { return 0.25; }

technique Stencil
{
    pass { VertexShader = PostProcessVS; PixelShader = PS_Mark; RenderTarget = Out;
           StencilEnable = true; StencilPass = REPLACE; StencilRef = 1; StencilFunc = ALWAYS; }
    pass { VertexShader = PostProcessVS; PixelShader = PS_One; RenderTarget = Out;
           StencilEnable = true; StencilFunc = EQUAL; StencilRef = 1; StencilPass = KEEP; }
    pass { VertexShader = PostProcessVS; PixelShader = PS_Quarter; RenderTarget = Out;
           StencilEnable = true; StencilFunc = NOTEQUAL; StencilRef = 1; StencilReadMask = 0xFF; }
}
