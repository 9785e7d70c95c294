#pragma once
static const float OnceA = 0.25;
