static const float WinValue = 0.375;
