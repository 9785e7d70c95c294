// Probe: a compute pass (ReShade 5+). Groups of 8 x 8 threads write Grid through a storage object: red the
// pixel's x, green its y, blue the sum of x over its group's 64 threads (groupshared memory and a barrier),
// alpha 1. A pixel pass then reads Grid with tex2Dfetch and writes it to the back buffer; a second compute pass
// reads Grid back through the storage object (tex2Dfetch on storage) into Copy.
#include "ReShade.fxh"

texture Grid { Width = 16; Height = 16; Format = RGBA32F; };
sampler sGrid { Texture = Grid; };
storage2D stGrid { Texture = Grid; };
texture Copy { Width = 16; Height = 16; Format = RGBA16F; };
storage2D stCopy { Texture = Copy; MipLevel = 0; };

groupshared float Sum[64];

void CS_Grid(uint3 id : SV_DispatchThreadID, uint3 tid : SV_GroupThreadID)
{
    uint i = tid.y * 8 + tid.x;
    Sum[i] = float(id.x);
    barrier();
    float total = 0.0;
    for (uint k = 0; k < 64; k++)
        total += Sum[k];
    tex2Dstore(stGrid, id.xy, float4(id.x, id.y, total, 1.0));
}

void CS_Copy(uint3 id : SV_DispatchThreadID)
{
    tex2Dstore(stCopy, int2(id.xy), tex2Dfetch(stGrid, id.xy) * 0.5);
}

float4 PS_Show(float4 vpos : SV_Position) : SV_Target
{
    return tex2Dfetch(sGrid, int2(vpos.xy) % 16);
}

technique Compute
{
    pass { ComputeShader = CS_Grid<8, 8>; DispatchSizeX = 2; DispatchSizeY = 16 / 8; }
    pass { ComputeShader = CS_Copy<8, 8, 1>; DispatchSizeX = 2; DispatchSizeY = 2; }
    pass { VertexShader = PostProcessVS; PixelShader = PS_Show; }
}
