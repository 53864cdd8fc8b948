#pragma once
// The whole nexting library: observation → tile coder → φ → questions → learner bank → predictions, and
// the pipeline that composes them.

#include "nexting/config.hpp"
#include "nexting/core/check.hpp"
#include "nexting/core/threads.hpp"
#include "nexting/features/tile_coder.hpp"
#include "nexting/features/sparse_features.hpp"
#include "nexting/features/tiling.hpp"
#include "nexting/gvf/cumulant.hpp"
#include "nexting/gvf/gamma.hpp"
#include "nexting/gvf/horde.hpp"
#include "nexting/gvf/observation.hpp"
#include "nexting/gvf/policy.hpp"
#include "nexting/gvf/question.hpp"
#include "nexting/learn/learner_bank.hpp"
#include "nexting/learn/learners.hpp"
#include "nexting/learn/trace_group.hpp"
#include "nexting/pipeline/pipeline.hpp"
