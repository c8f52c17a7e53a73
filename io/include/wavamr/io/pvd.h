#pragma once
/// @file pvd.h
/// ParaView's collection file (.pvd): a time series of VTK files that ParaView
/// plays as one dataset.

#include <string>
#include <utility>
#include <vector>

namespace wavamr {

/// Writes @p path (atomically) listing (time, file) pairs; files are written
/// relative to the collection's folder when they lie inside it.
void writePvdCollection(const std::string& path, const std::vector<std::pair<double, std::string>>& steps);

/// Writes ParaView's file-series JSON (`NAME.vtkhdf.series`: "file-series-version"
/// "1.0", "files": [{"name", "time"}]) for formats a .pvd cannot list (VTKHDF);
/// names relative to the series' folder when inside it. Atomic.
void writeFileSeriesCollection(const std::string& path, const std::vector<std::pair<double, std::string>>& steps);

}  // namespace wavamr
