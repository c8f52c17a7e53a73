#pragma once
/// @file complete.h
/// Completion of an adaptive wavelet grid to an AMR tree by cell bisection
/// (seed paper, section 5.5 and Figure 3).
///
/// Rule: a kept point of level j (a kept detail) bisects every level-(j-1)
/// cell whose closure contains it, whether it lies inside the cell, on a face
/// or on an edge; so the point becomes a corner of all the cells around it.
/// Bisecting a cell implies bisecting its ancestors. Nothing else is split:
/// the split cells of level l are exactly the level-l cells whose closure
/// contains a kept point of a level finer than l, and the leaves are the
/// children of split cells (and unsplit roots) that are not split themselves.
/// The AMR nodes are the leaves' corners; the ones that are not kept wavelet
/// points are the paper's white circles.

#include <string>

#include "wavamr/amr/tree.h"
#include "wavamr/parallel.h"
#include "wavamr/wavelet/field.h"

namespace wavamr {

/// Options of completeByBisection().
struct CompleteOptions {
    ProgressCallback progress;  ///< optional progress / interrupt. Default none.
};

/// Builds the minimal AMR tree in which every kept point of @p field is a
/// corner of every leaf whose closure contains it.
/// @param field [in] a (thresholded) wavelet field; its grid becomes the tree's.
/// @param options [in] see CompleteOptions.
/// @return leaves sorted by level then lower-corner index (tree.h).
/// @throws RuntimeError if the progress callback asks to stop.
AmrTree completeByBisection(const WaveletField& field, const CompleteOptions& options = {});

/// Validator (STYLE.md 6): true if @p tree is the completion of @p field, i.e.
/// (1) its grid is the field's, leaves are sorted, unique, on their level's
/// grid, and tile the padded domain exactly once;
/// (2) no leaf of a level coarser than a kept point's contains that point in
/// its closure (every kept point is a corner of all leaves around it);
/// (3) minimal: every split cell contains in its closure a kept point of a
/// finer level (no leaf could be coarser without losing a kept point).
/// @param why [out] if not null and the check fails, what failed.
bool isComplete(const AmrTree& tree, const WaveletField& field, std::string* why = nullptr);

}  // namespace wavamr
