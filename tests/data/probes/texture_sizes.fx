// Probe: texture sizes from a float expression (BUFFER_WIDTH * 0.5, BUFFER_HEIGHT / 2.25: truncated) and from a
// file-scope static const (SMALL). At a 32 x 18 frame: Out 16 x 8, Small 4 x 4, both 1.
#include "ReShade.fxh"
static const int SMALL = 4;
texture Out { Width = BUFFER_WIDTH * 0.5; Height = BUFFER_HEIGHT / 2.25; Format = R32F; };
texture Small { Width = SMALL; Height = SMALL; Format = R32F; };
float PS(float4 vpos : SV_Position) : SV_Target { return 1.0; }
technique TextureSizes
{
    pass { VertexShader = PostProcessVS; PixelShader = PS; RenderTarget = Out; }
    pass { VertexShader = PostProcessVS; PixelShader = PS; RenderTarget = Small; }
}
