// SSILVB/Color.fxh: the back buffer's encoding. ReShade reports it in BUFFER_COLOR_SPACE (ReShade 5+):
// 1 sRGB (SDR, display-encoded), 2 scRGB (linear, HDR). vkBasalt defines nothing: its back buffers are SDR.
//
// Version history
//   1  first version.
#ifndef SSILVB_COLOR_FXH
#define SSILVB_COLOR_FXH
#define SSILVB_COLOR_VERSION 1

#if defined(BUFFER_COLOR_SPACE) && (BUFFER_COLOR_SPACE == 2)
  #define SSILVB_COLOR_LINEAR 1
#else
  #define SSILVB_COLOR_LINEAR 0
#endif

// IEC 61966-2-1 sRGB transfer functions.
float3 SSILVB_ToLinear(float3 c)
{
#if SSILVB_COLOR_LINEAR
    return c;
#else
    c = saturate(c);
    return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
#endif
}

float3 SSILVB_FromLinear(float3 c)
{
#if SSILVB_COLOR_LINEAR
    return c;
#else
    c = saturate(c);
    return c <= 0.0031308 ? c * 12.92 : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
#endif
}

#endif // SSILVB_COLOR_FXH
