// wavamr-mpi: the MPI converter (docs/mpi.md).
//
//   mpirun -np P wavamr-mpi convert IN.h5 -o OUT.vtkhdf|OUT.pvtu [--cells voxel|tetra]
//          [--compression zlib|lz4|none] [--compression-level N] [--json]
//
// Its own executable, linked with the parallel HDF5 (libhdf5_openmpi) and no
// VTK: Debian's VTK links the serial HDF5, and one process must never load
// both. Each rank reads its share of the blocks (space-filling-curve order,
// equal work), builds the cells of its blocks with the serial library code
// (wabbitTree, amrNodes, wabbitNodeValues, buildCellMesh), and writes its
// partition of one VTKHDF file collectively. Voxel and tetra cells of a block
// need nothing of the neighbours, so no halo is exchanged (halo_bytes 0).
// Exit status: 0 success, 1 runtime failure, 2 bad usage or bad input, the
// same on every rank; rank 0 prints the message once.
#include <hdf5.h>
#include <mpi.h>

#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <new>
#include <nlohmann/json.hpp>
#include <string>

#include "../../io/src/vtkhdf_part.h"
#include "partition.h"
#include "wavamr/amr/complete.h"
#include "wavamr/amr/evaluate.h"
#include "wavamr/amr/mesh.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/tetra/conforming.h"
#include "wavamr/io/chombo.h"
#include "wavamr/io/vtkhdf.h"
#include "wavamr/io/wabbit_export.h"
#include "wavamr/io/wavelet_file.h"
#include "wavamr/io/vtu_piece.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/parallel.h"
#include "wavamr/process_memory.h"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

int rank = 0, ranks = 1;

/// Runs @p work on every rank and agrees on the outcome: 0, or the worst exit
/// status of any rank (2 bad input, 1 failure) with the message of the lowest
/// rank that had it, printed once by rank 0. Returns the agreed status.
template <class Work>
int together(Work&& work) {
    int status = 0;
    std::string message;
    try {
        work();
    } catch (const wavamr::InputError& e) {
        status = 2, message = e.what();
    } catch (const std::bad_alloc&) {
        status = 1, message = "out of memory";
    } catch (const std::exception& e) {
        status = 1, message = e.what();
    }
    int worst = 0;
    MPI_Allreduce(&status, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    if (worst == 0) return 0;
    int mine = status == worst ? rank : ranks, from = ranks;
    MPI_Allreduce(&mine, &from, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    int length = int(message.size());
    MPI_Bcast(&length, 1, MPI_INT, from, MPI_COMM_WORLD);
    message.resize(std::size_t(length));
    MPI_Bcast(message.data(), length, MPI_CHAR, from, MPI_COMM_WORLD);
    if (rank == 0) std::cerr << "wavamr-mpi: " << message << (from != 0 ? " (rank " + std::to_string(from) + ")" : "") << std::endl;
    return worst;
}

std::vector<long long> gather(long long v) {
    std::vector<long long> all(std::size_t(ranks), 0);
    MPI_Allgather(&v, 1, MPI_LONG_LONG, all.data(), 1, MPI_LONG_LONG, MPI_COMM_WORLD);
    return all;
}
std::vector<double> gather(double v) {
    std::vector<double> all(std::size_t(ranks), 0);
    MPI_Allgather(&v, 1, MPI_DOUBLE, all.data(), 1, MPI_DOUBLE, MPI_COMM_WORLD);
    return all;
}

struct Args {
    std::string input, output, cells = "voxel", compression = "zlib", centering = "cell";
    int compressionLevel = 1, threads = 0;
    bool json = false;
};

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// The piece of rank @p r beside @p output: STEM_R.vtu.
std::string pieceName(const std::string& output, int r) {
    const std::string ext = wavamr::extensionOf(output);
    return output.substr(0, output.size() - ext.size()) + "_" + std::to_string(r) + ".vtu";
}

/// .pvtu output: each rank writes its piece to a temporary name, rank 0 the
/// .pvtu; only when all have succeeded are they renamed (pieces first).
int writePieces(const Args& a, const wavamr::CellMesh& mesh, double& seconds, long long& bytes) {
    using namespace wavamr;
    const auto t = Clock::now();
    std::unique_ptr<AtomicOutput> piece, list;
    int status = together([&] {
        piece = std::make_unique<AtomicOutput>(pieceName(a.output, rank));
        writeVtuPiece(piece->tempPath(), mesh, piece->target());
        bytes = fileBytes(piece->tempPath());
        if (rank == 0) {
            list = std::make_unique<AtomicOutput>(a.output);
            std::vector<std::string> names;
            for (int r = 0; r < ranks; ++r) names.push_back(std::filesystem::path(pieceName(a.output, r)).filename().string());
            writePvtu(list->tempPath(), mesh, names, a.output);
        }
    });
    if (status) return status;
    status = together([&] { piece->commit(); });
    if (status) return status;
    status = together([&] {
        if (rank == 0) list->commit();
    });
    seconds = since(t);
    return status;
}

bool isChomboPath(const std::string& path) {
    const std::string ext = wavamr::extensionOf(path);
    return ext == ".hdf5";
}

/// Creates @p temp with the MPI-IO driver on every rank, runs @p body(file,
/// dxpl) and closes it; a failure anywhere throws (agreed by the caller).
template <class Body>
void withSharedFile(const std::string& temp, const std::string& shownAs, Body&& body) {
    using namespace wavamr;
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS), fcpl = H5Pcreate(H5P_FILE_CREATE), dxpl = H5Pcreate(H5P_DATASET_XFER);
    H5Pset_fapl_mpio(fapl, MPI_COMM_WORLD, MPI_INFO_NULL);
    H5Pset_obj_track_times(fcpl, 0);
    H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    const hid_t file = H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, fcpl, fapl);
    H5Pclose(fapl);
    H5Pclose(fcpl);
    if (file < 0) {
        H5Pclose(dxpl);
        throw RuntimeError(fileMessage(shownAs, "cannot create the HDF5 file (parallel HDF5, MPI-IO)"));
    }
    try {
        body(file, dxpl);
    } catch (...) {
        H5Pclose(dxpl);
        H5Fclose(file);
        throw;
    }
    H5Pclose(dxpl);
    if (H5Fclose(file) < 0) throw RuntimeError(fileMessage(shownAs, "HDF5 failed to close the file (disk full?)"));
}

/// The temporary file beside @p output, named by rank 0 (which renames it at
/// the end: @p out) and sent to every rank. Returns the agreed status.
int sharedTemp(const std::string& output, std::unique_ptr<wavamr::AtomicOutput>& out, std::string& temp) {
    int status = together([&] {
        if (rank == 0) {
            out = std::make_unique<wavamr::AtomicOutput>(output);
            temp = out->tempPath();
        }
    });
    if (status) return status;
    int length = int(temp.size());
    MPI_Bcast(&length, 1, MPI_INT, 0, MPI_COMM_WORLD);
    temp.resize(std::size_t(length));
    MPI_Bcast(temp.data(), length, MPI_CHAR, 0, MPI_COMM_WORLD);
    return 0;
}

/// Writes @p output as one HDF5 file shared by every rank: the temporary beside
/// it named by rank 0 (sharedTemp), @p body(file, dxpl) on every rank inside
/// withSharedFile, then the rename by rank 0. Returns the agreed status; on
/// failure nothing is left (the temporary goes with rank 0's AtomicOutput).
template <class Body>
int writeSharedOutput(const std::string& output, Body&& body) {
    std::unique_ptr<wavamr::AtomicOutput> out;
    std::string temp;
    int status = sharedTemp(output, out, temp);
    if (status) return status;
    status = together([&] { withSharedFile(temp, output, body); });
    if (status) return status;
    return together([&] {
        if (rank == 0) out->commit();
    });
}

/// Chombo .hdf5 output (docs/mpi.md): every rank plans the file's levels and
/// boxes from the layout (O(blocks), the same on every rank: nothing to
/// gather), owns the boxes of its blocks and the refined tiles at their
/// corners, finds by a dry run which blocks its boxes read (its own and a
/// halo of neighbours'), reads those by hyperslabs, and writes its boxes'
/// values collectively into the one file.
int convertChombo(const Args& a, const wavamr::WabbitData& layout, Clock::time_point t0) {
    using namespace wavamr;
    std::unique_ptr<WabbitChomboParts> parts;
    std::vector<std::vector<int>> owner;
    std::vector<std::size_t> own, read;
    WabbitData data;
    std::vector<int> slot;
    double tRead = 0, tMesh = 0, tWrite = 0, tPlan = 0;
    long long bytesRead = 0, haloBytes = 0, bytesWritten = 0, boxes = 0;
    int status = together([&] {
        const auto t = Clock::now();
        ChomboExportOptions co;
        co.nodeCentred = a.centering == "node";
        parts = std::make_unique<WabbitChomboParts>(layout, a.output, co);
        std::vector<int> blockWriter(layout.blocks.size(), 0);
        const std::vector<std::size_t> order = mpi::curveOrder(layout);
        for (int r = 0; r < ranks; ++r)
            for (std::size_t b : mpi::shareOf(order, r, ranks)) blockWriter[b] = r;
        owner = parts->boxWriters(blockWriter);
        own = mpi::shareOf(order, rank, ranks);
        tPlan = since(t);
        read = parts->blocksRead(owner, rank);
        tMesh = since(t);
    });
    if (status) return status;
    status = together([&] {
        const auto t = Clock::now();
        // Own blocks and the halo: one read of the union (ascending).
        std::vector<std::size_t> pick;
        std::set_union(own.begin(), own.end(), read.begin(), read.end(), std::back_inserter(pick));
        read = pick;
        if (!pick.empty()) data = readWabbitBlocks(a.input, pick);
        slot.assign(layout.blocks.size(), -1);
        for (std::size_t i = 0; i < pick.size(); ++i) slot[pick[i]] = int(i);
        const long long npb = (long long)layout.nodesPerBlock();
        bytesRead = (long long)pick.size() * npb * 8;
        haloBytes = (long long)(pick.size() - own.size()) * npb * 8;
        tRead = since(t);
    });
    if (status) return status;
    // The norm note: the largest |value| over every rank's own blocks.
    double mine = 0, norm = 0;
    for (std::size_t i = 0; i < read.size(); ++i)
        if (std::binary_search(own.begin(), own.end(), read[i]))
            for (long long q = 0; q < (long long)layout.nodesPerBlock(); ++q)
                mine = std::max(mine, std::abs(data.values[0][std::size_t((long long)i * layout.nodesPerBlock() + q)]));
    MPI_Allreduce(&mine, &norm, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    parts->setNorm(norm);
    static const std::vector<double> none;
    parts->setValues(data.values.empty() ? none : data.values[0], slot);

    {
        const auto t = Clock::now();
        ChomboShare share;
        share.writer = rank;
        share.writers = ranks;
        share.owner = owner;
        const ChomboFile& f = parts->file();
        for (std::size_t l = 0; l < f.levels.size(); ++l)
            for (std::size_t n = 0; n < f.levels[l].boxes.size(); ++n)
                if (owner[l][n] == rank) {
                    ++boxes;
                    bytesWritten += 8 * chomboBoxValues(f.levels[l].boxes[n], f.spaceDim, f.nodeCentred);
                }
        status = writeSharedOutput(a.output, [&](hid_t file, hid_t dxpl) {
            share.dxpl = dxpl;
            writeChomboShared(file, a.output, f, [&](std::size_t level, std::size_t first, std::size_t end, double* v) {
                parts->fill(level, first, end, v);
            }, share);
        });
        tWrite = since(t);
        if (status) return status;
    }

    const double seconds = since(t0);
    const auto sec = gather(seconds), rd = gather(tRead), build = gather(tMesh), write = gather(tWrite);
    const auto peak = gather(wavamr::peakRssBytes()), inBytes = gather(bytesRead), outBytes = gather(bytesWritten), halo = gather(haloBytes);
    const auto blocks = gather((long long)own.size()), held = gather((long long)read.size()), nboxes = gather(boxes);
    const auto plan = gather(tPlan);
    if (rank == 0 && a.json) {
        long long peakMax = 0, peakSum = 0, haloSum = 0, boxSum = 0;
        double secMax = 0, secSum = 0;
        json perRank = json::array();
        for (std::size_t r = 0; r < std::size_t(ranks); ++r) {
            peakMax = std::max(peakMax, peak[r]);
            peakSum += peak[r];
            secMax = std::max(secMax, sec[r]);
            secSum += sec[r];
            haloSum += halo[r];
            boxSum += nboxes[r];
            perRank.push_back({{"rank", r}, {"blocks", blocks[r]}, {"blocks_held", held[r]}, {"boxes", nboxes[r]}, {"seconds", sec[r]},
                               {"seconds_read", rd[r]}, {"seconds_mesh", build[r]}, {"seconds_plan", plan[r]}, {"seconds_write", write[r]},
                               {"bytes_read", inBytes[r]},
                               {"bytes_written", outBytes[r]}, {"peak_rss_bytes", peak[r]}, {"halo_bytes", halo[r]}});
        }
        const json j = {{"input", a.input},
                        {"output", a.output},
                        {"format", "chombo"},
                        {"ranks", ranks},
                        {"partition", "Morton order of the blocks, equal work; a box with its block, a refined tile with the block at its corner"},
                        {"blocks", (long long)layout.blocks.size()},
                        {"levels", (long long)parts->file().levels.size()},
                        {"boxes", boxSum},
                        {"compression", "none"},
                        {"bytes", fileBytes(a.output)},
                        {"seconds", secMax},
                        {"imbalance", secSum > 0 ? secMax / (secSum / ranks) : 1.0},
                        {"peak_rss_bytes_max", peakMax},
                        {"peak_rss_bytes_sum", peakSum},
                        {"halo_bytes", haloSum},
                        {"per_rank", perRank}};
        std::cout << j.dump(2) << std::endl;
    }
    return 0;
}

int convert(const Args& a) {
    using namespace wavamr;
    const auto t0 = Clock::now();
    WabbitData layout;
    std::vector<std::size_t> pick;
    WabbitData data;
    AmrTree tree;
    CellMesh mesh;
    detail::VtkHdfLayout parts;
    VtkHdfWriteOptions wo;
    double tRead = 0, tMesh = 0, tWrite = 0;
    long long bytesRead = 0, bytesWritten = 0, fieldBytes = 0, units = 0, unitsAll = 0, haloLeaves = 0;
    double stage[4] = {0, 0, 0, 0};  // the mesh stage's parts: tree, nodes, values, cells
    bool wavelet = false;

    int status = together([&] {
        if (a.cells != "voxel" && a.cells != "tetra" && a.cells != "conforming")
            throw InputError("--cells: wavamr-mpi writes voxel, tetra or (wavelet files) conforming cells ('" + a.cells +
                             "': the Delaunay mesh is one global triangulation of every node; use the serial wavamr)");
        const bool chombo = isChomboPath(a.output);
        if (!isVtkHdfPath(a.output) && extensionOf(a.output) != ".pvtu" && !chombo)
            throw InputError(fileMessage(a.output, "wavamr-mpi writes .vtkhdf (one partition per rank), .pvtu (one .vtu piece per rank) "
                                                   "or Chombo .hdf5 (boxes written collectively)"));
        if (!chombo) {
            wo.compression = parseVtkCompression(a.compression);
            wo.compressionLevel = a.compressionLevel;
            checkVtkHdfCompression(a.output, wo.compression);
        }
        checkOutputPath(a.output);
        wavelet = isWaveletFile(a.input);
        if (wavelet) {
            if (chombo) throw InputError(fileMessage(a.output, "wavamr-mpi writes Chombo files of WABBIT input only; use the serial wavamr for *.wlt.h5"));
            return;
        }
        if (!isWabbitFile(a.input)) throw InputError(fileMessage(a.input, "not a WABBIT file nor a wavelet file (*.wlt.h5), which wavamr-mpi reads"));
        if (a.cells == "conforming")
            throw InputError("--cells conforming: wavamr-mpi meshes WABBIT blocks as voxel or tetra cells only (a block's conforming "
                             "split needs the levels of the neighbouring blocks' leaves, not exchanged between ranks); use the serial wavamr");
        layout = wabbitLayout(a.input);
        pick = mpi::shareOf(mpi::curveOrder(layout), rank, ranks);
    });
    if (status) return status;
    if (isChomboPath(a.output)) return convertChombo(a, layout, t0);

    // A wavelet file: every rank reads the whole coefficient list (O(kept),
    // small against the field it codes), completes the same tree and takes
    // its share of the leaves in Morton order; each evaluates the inverse
    // transform at its own leaves' nodes only (nodeValues: exact per point).
    WaveletField field;
    if (wavelet) {
        status = together([&] {
            const auto t = Clock::now();
            field = readWaveletFile(a.input);
            bytesRead = (long long)fileBytes(a.input);
            fieldBytes = (long long)(field.coarse.size() * sizeof(double) + field.index.size() * sizeof(field.index[0]) +
                                     field.value.size() * sizeof(double));
            tRead = since(t);
        });
        if (status) return status;
        status = together([&] {
            const auto t = Clock::now();
            auto lap = Clock::now();
            auto split = [&](double& into) {
                into = since(lap);
                lap = Clock::now();
            };
            const AmrTree all = completeByBisection(field);
            split(stage[0]);
            const std::vector<std::size_t> mine = mpi::shareOf(mpi::leafCurveOrder(all), rank, ranks);
            units = (long long)mine.size();
            unitsAll = (long long)croppedLeaves(all).size();
            if (a.cells == "conforming") {
                // The leaves' faces are split by the corners of the leaves
                // around them: the tree keeps those (every rank holds the whole
                // tree, so nothing is exchanged) and only the share is meshed.
                std::vector<std::size_t> context;  // leaves dropped by cropping put no node anywhere: left out
                {
                    std::vector<std::uint8_t> shown(std::size_t(all.leafCount()), 0);
                    for (const std::int64_t t : croppedLeaves(all)) shown[std::size_t(t)] = 1;
                    for (const std::size_t t : mpi::withNeighbours(all, mine))
                        if (shown[t]) context.push_back(t);
                }
                haloLeaves = (long long)(context.size() - mine.size());
                tree = mpi::leafSubset(all, context);
                ConformingOptions co;
                for (std::size_t q = 0, m = 0; q < context.size(); ++q)
                    if (m < mine.size() && context[q] == mine[m]) co.leaves.push_back(std::int64_t(q)), ++m;
                const AmrNodes nodes = amrNodes(tree);
                split(stage[1]);
                std::vector<double> values = nodeValues(nodes, field);
                split(stage[2]);
                mesh = buildConformingMesh(tree, nodes, std::move(values), field, co);
            } else {
                tree = mpi::leafSubset(all, mine);
                const AmrNodes nodes = amrNodes(tree);
                split(stage[1]);
                std::vector<double> values = nodeValues(nodes, field);
                split(stage[2]);
                MeshOptions mo;
                mo.cells = a.cells == "voxel" ? LeafCells::Box : LeafCells::SixTetra;
                mesh = buildCellMesh(tree, nodes, std::move(values), field, mo);
            }
            split(stage[3]);
            tMesh = since(t);
        });
        if (status) return status;
    }

    if (!wavelet) status = together([&] {
        const auto t = Clock::now();
        if (!pick.empty()) {
            data = readWabbitBlocks(a.input, pick);
            bytesRead = (long long)(pick.size()) * data.nodesPerBlock() * 8;
        }
        tRead = since(t);
    });
    if (status) return status;

    if (!wavelet) status = together([&] {
        const auto t = Clock::now();
        WaveletField shell;  // what the mesh needs of a field: grid, geometry, name
        if (!pick.empty()) {
            shell.grid = wabbitGrid(data);
            shell.name = data.fieldNames.front();
            for (int ax = 0; ax < data.dim; ++ax) shell.spacing[std::size_t(ax)] = data.domain[std::size_t(ax)] / data.fineCells[std::size_t(ax)];
            auto lap = Clock::now();
            auto split = [&](double& into) {
                into = since(lap);
                lap = Clock::now();
            };
            tree = wabbitTree(data, shell.grid);
            split(stage[0]);
            const AmrNodes nodes = amrNodes(tree);
            split(stage[1]);
            std::vector<double> values = wabbitNodeValues(data, nodes);
            data = WabbitData();  // the blocks' values are now the nodes'
            split(stage[2]);
            MeshOptions mo;
            mo.cells = a.cells == "voxel" ? LeafCells::Box : LeafCells::SixTetra;
            mesh = buildCellMesh(tree, nodes, std::move(values), shell, mo);
            split(stage[3]);
        } else {
            mesh.fieldName = layout.fieldNames.front();
        }
        tMesh = since(t);
    });
    if (status) return status;

    // Every rank's counts, one id width for all, one field name.
    const std::vector<long long> nodes = gather((long long)mesh.nodeCount()), cells = gather((long long)mesh.cellCount());
    const int npc = mesh.cellCount() > 0 ? mesh.nodesPerCell : 0;
    const std::vector<long long> npcs = gather((long long)npc);
    int wide = mesh.wideIds() ? 1 : 0, anyWide = 0;
    MPI_Allreduce(&wide, &anyWide, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    long long maxNpc = 0;
    for (long long n : npcs) maxNpc = std::max(maxNpc, n);
    if (mesh.cellCount() == 0) {  // an empty partition: the others' cell type
        mesh.nodesPerCell = int(maxNpc);
    }
    if (anyWide && !mesh.wideIds()) {
        mesh.conn64.assign(mesh.conn32.begin(), mesh.conn32.end());
        mesh.conn32 = {};
    }
    parts.part = rank;
    for (int r = 0; r < ranks; ++r) {
        parts.nodes.push_back(nodes[std::size_t(r)]);
        parts.cells.push_back(cells[std::size_t(r)]);
        parts.ids.push_back(cells[std::size_t(r)] * npcs[std::size_t(r)]);
    }
    parts.wideIds = anyWide != 0;
    parts.fieldName = wavelet ? field.name : layout.fieldNames.front();
    if (!wavelet) {
        units = (long long)pick.size();
        unitsAll = (long long)layout.blocks.size();
    }

    if (extensionOf(a.output) == ".pvtu") {
        status = writePieces(a, mesh, tWrite, bytesWritten);
        if (status) return status;
    } else {
        const auto t = Clock::now();
        status = writeSharedOutput(a.output, [&](hid_t file, hid_t dxpl) { detail::writeVtkHdfPartition(file, mesh, parts, wo, dxpl, a.output); });
        tWrite = since(t);
        if (status) return status;
        bytesWritten = (long long)(mesh.points.size() * 4 + mesh.values.size() * 9 + mesh.cellLevel.size() * 2) +
                       (long long)(mesh.cellCount() * mesh.nodesPerCell + mesh.cellCount() + 1) * (parts.wideIds ? 8 : 4);
    }

    // Figures, gathered on rank 0.
    const double seconds = since(t0);
    const auto sec = gather(seconds), read = gather(tRead), build = gather(tMesh), write = gather(tWrite);
    const auto peak = gather(wavamr::peakRssBytes()), inBytes = gather(bytesRead), outBytes = gather(bytesWritten);
    const auto blocks = gather(units), kept = gather(fieldBytes), context = gather(haloLeaves);
    const auto sTree = gather(stage[0]), sNodes = gather(stage[1]), sValues = gather(stage[2]), sCells = gather(stage[3]);
    const char* unit = wavelet ? "leaves" : "blocks";
    if (rank == 0 && a.json) {
        long long peakMax = 0, peakSum = 0, cellSum = 0, pieceBytes = 0;
        double secMax = 0, secSum = 0;
        for (int r = 0; r < ranks; ++r) {
            peakMax = std::max(peakMax, peak[std::size_t(r)]);
            peakSum += peak[std::size_t(r)];
            secMax = std::max(secMax, sec[std::size_t(r)]);
            secSum += sec[std::size_t(r)];
            cellSum += cells[std::size_t(r)];
            pieceBytes += outBytes[std::size_t(r)];
        }
        const bool pvtu = extensionOf(a.output) == ".pvtu";
        json perRank = json::array();
        for (int r = 0; r < ranks; ++r) {
            perRank.push_back({{"rank", r}, {unit, blocks[std::size_t(r)]}, {"nodes", nodes[std::size_t(r)]}, {"cells", cells[std::size_t(r)]},
                               {"seconds", sec[std::size_t(r)]}, {"seconds_read", read[std::size_t(r)]}, {"seconds_mesh", build[std::size_t(r)]},
                               {"seconds_write", write[std::size_t(r)]}, {"bytes_read", inBytes[std::size_t(r)]},
                               {"bytes_written", outBytes[std::size_t(r)]}, {"peak_rss_bytes", peak[std::size_t(r)]}, {"halo_bytes", 0}});
            perRank.back()["seconds_mesh_parts"] = {{"tree", sTree[std::size_t(r)]}, {"nodes", sNodes[std::size_t(r)]},
                                                    {"values", sValues[std::size_t(r)]}, {"cells", sCells[std::size_t(r)]}};
            if (wavelet) {
                perRank.back()["field_bytes"] = kept[std::size_t(r)];  // the whole coefficient list, on every rank
                perRank.back()["halo_leaves"] = context[std::size_t(r)];  // neighbours' leaves kept for a conforming mesh (from the tree, not exchanged)
            }
        }
        const json j = {{"input", a.input},
                        {"output", a.output},
                        {"ranks", ranks},
                        {"partition", std::string("Morton order of the ") + unit + ", equal work"},
                        {unit, unitsAll},
                        {"cells", cellSum},
                        {"cell_type", cellTypeName(mesh.cellType)},
                        {"compression", pvtu ? std::string("none") : a.compression},
                        {"bytes", fileBytes(a.output) + (pvtu ? pieceBytes : 0)},  // .pvtu: with its pieces
                        {"seconds", secMax},
                        {"imbalance", secSum > 0 ? secMax / (secSum / ranks) : 1.0},
                        {"peak_rss_bytes_max", peakMax},
                        {"peak_rss_bytes_sum", peakSum},
                        {"halo_bytes", 0},
                        {"per_rank", perRank}};
        std::cout << j.dump(2) << std::endl;
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    CLI::App app{"wavamr-mpi: MPI conversion of WABBIT files to one VTKHDF file (one partition per rank)", "wavamr-mpi"};
    app.require_subcommand(1);
    Args a;
    CLI::App* cmd = app.add_subcommand("convert", "Convert a WABBIT file: each rank reads its share of the blocks and writes its partition");
    cmd->add_option("input", a.input, "WABBIT file (HDF5)")->required();
    cmd->add_option("-o,--output", a.output, "Output .vtkhdf (VTKHDF 1.0 UnstructuredGrid, one partition per rank), .pvtu "
                                              "(one OUT_RANK.vtu piece per rank, raw binary) or .hdf5 (Chombo, boxes written collectively)")->required();
    cmd->add_option("--cells", a.cells, "voxel (one VTK_VOXEL per leaf cell) or tetra (six VTK_TETRA per leaf cell) (default voxel)");
    cmd->add_option("--centering", a.centering, "Chombo .hdf5: values at cell centres (cell) or nodes (node) (default cell)")
        ->check(CLI::IsMember({"cell", "node"}));
    cmd->add_option("--compression", a.compression, "zlib, lz4 or none (default zlib)");
    cmd->add_option("--compression-level", a.compressionLevel, "deflate level 1..9 (default 1)")->check(CLI::Range(1, 9));
    cmd->add_option("--threads", a.threads, "threads per rank (default: TBB's choice)")->check(CLI::Range(0, 1024));
    cmd->add_flag("--json", a.json, "Print the figures (rank 0) as one JSON object");
    int status = 0;
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (rank == 0) status = app.exit(e);
        else status = e.get_exit_code();
        status = status == 0 ? 0 : 2;
    }
    if (status == 0 && cmd->parsed()) {
        std::unique_ptr<tbb::global_control> limit;
        if (a.threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(a.threads));
        status = convert(a);
    }
    MPI_Finalize();
    return status;
}
