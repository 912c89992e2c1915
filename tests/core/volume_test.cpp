// SPDX-License-Identifier: BSD-3-Clause
#include "test_support.h"
