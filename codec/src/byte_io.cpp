// byte_io is header-only; this file keeps one translation unit per stage.
#include "byte_io.h"
