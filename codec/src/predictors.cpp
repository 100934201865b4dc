// Predictors are inline (they run once per point in the decoder's hot loop).
#include "predictors.h"
