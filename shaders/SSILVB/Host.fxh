// SSILVB/Host.fxh: the only place where hosts differ (ReShade 5/6, GShade, vkBasalt's 2020 FX compiler,
// and the SSILVB harness, which presents itself as ReShade 6 on Vulkan).
#ifndef _SSILVB_HOST_FXH
#define _SSILVB_HOST_FXH

// Direct3D 9 (shader model 3) has no integer operations, and a visibility bitmask is made of them.
#if defined(__RENDERER__) && (__RENDERER__ < 0xa000)
  #error "SSILVB needs integer operations: Direct3D 10 or newer, OpenGL or Vulkan. Direct3D 9 is not supported."
#endif

// countbits arrived in ReShade 5.0. BUFFER_COLOR_BIT_DEPTH alone does not tell: ReShade 4.4-4.9 define it
// too, and vkBasalt's compiler (a mid-2020 copy of ReShade's) lacks both. Define _SSILVB_HOST_MODERN=0 to force
// the shims on a modern host.
#ifndef _SSILVB_HOST_MODERN
  #if defined(BUFFER_COLOR_BIT_DEPTH) && defined(__RESHADE__) && (__RESHADE__ >= 50000)
    #define _SSILVB_HOST_MODERN 1
  #else
    #define _SSILVB_HOST_MODERN 0
  #endif
#endif

// Number of set bits of a 32-bit mask.
uint SSILVB_CountBits(uint v)
{
#if _SSILVB_HOST_MODERN
    return countbits(v);
#else
    // Parallel bit count ("Bit Twiddling Hacks", S. E. Anderson, graphics.stanford.edu/~seander/bithacks.html).
    v = v - ((v >> 1u) & 0x55555555u);
    v = (v & 0x33333333u) + ((v >> 2u) & 0x33333333u);
    return (((v + (v >> 4u)) & 0x0F0F0F0Fu) * 0x01010101u) >> 24u;
#endif
}

#endif // _SSILVB_HOST_FXH
