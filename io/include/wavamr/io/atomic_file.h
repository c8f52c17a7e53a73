#pragma once
/// @file atomic_file.h
/// Kept for code written against wavamr 0.1: the atomic output helpers now
/// live in the core target (wavamr/atomic_file.h, wavamr::core).
#include "wavamr/atomic_file.h"
