// included twice, and includes a.fxh again
#pragma once
#include "a.fxh"
static const float OnceB = OnceA * 2.0;
