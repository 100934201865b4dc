// The range coder is header-only so that its hot paths inline into the decoder.
#include "range_coder.h"
