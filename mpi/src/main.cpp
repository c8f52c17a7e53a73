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
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <new>
#include <nlohmann/json.hpp>
#include <string>

#include "../../io/src/vtkhdf_part.h"
#include "partition.h"
#include "wavamr/amr/mesh.h"
#include "wavamr/amr/nodes.h"
#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/vtkhdf.h"
#include "wavamr/io/vtu_piece.h"
#include "wavamr/io/wabbit.h"
#include "wavamr/parallel.h"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

int rank = 0, ranks = 1;

/// Peak resident memory of this process (the kernel's VmHWM), in bytes.
long long peakRss() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stoll(line.substr(6)) * 1024;
    return 0;
}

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
    std::string input, output, cells = "voxel", compression = "zlib";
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
    long long bytesRead = 0, bytesWritten = 0;

    int status = together([&] {
        if (a.cells != "voxel" && a.cells != "tetra")
            throw InputError("--cells: wavamr-mpi writes voxel or tetra cells ('" + a.cells +
                             "': the conforming and Delaunay meshes need the neighbours' levels, not exchanged yet; use the serial wavamr)");
        if (!isVtkHdfPath(a.output) && extensionOf(a.output) != ".pvtu")
            throw InputError(fileMessage(a.output, "wavamr-mpi writes .vtkhdf (one partition per rank) or .pvtu (one .vtu piece per rank)"));
        wo.compression = parseVtkCompression(a.compression);
        wo.compressionLevel = a.compressionLevel;
        checkVtkHdfCompression(a.output, wo.compression);
        checkOutputPath(a.output);
        if (!isWabbitFile(a.input)) throw InputError(fileMessage(a.input, "not a WABBIT file (wavamr-mpi reads WABBIT files)"));
        layout = wabbitLayout(a.input);
        pick = mpi::shareOf(mpi::curveOrder(layout), rank, ranks);
    });
    if (status) return status;

    status = together([&] {
        const auto t = Clock::now();
        if (!pick.empty()) {
            data = readWabbitBlocks(a.input, pick);
            bytesRead = (long long)(pick.size()) * data.nodesPerBlock() * 8;
        }
        tRead = since(t);
    });
    if (status) return status;

    status = together([&] {
        const auto t = Clock::now();
        WaveletField shell;  // what the mesh needs of a field: grid, geometry, name
        if (!pick.empty()) {
            shell.grid = wabbitGrid(data);
            shell.name = data.fieldNames.front();
            for (int ax = 0; ax < data.dim; ++ax) shell.spacing[std::size_t(ax)] = data.domain[std::size_t(ax)] / data.fineCells[std::size_t(ax)];
            tree = wabbitTree(data, shell.grid);
            const AmrNodes nodes = amrNodes(tree);
            std::vector<double> values = wabbitNodeValues(data, nodes);
            data = WabbitData();  // the blocks' values are now the nodes'
            MeshOptions mo;
            mo.cells = a.cells == "voxel" ? LeafCells::Box : LeafCells::SixTetra;
            mesh = buildCellMesh(tree, nodes, std::move(values), shell, mo);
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
    parts.fieldName = layout.fieldNames.front();

    if (extensionOf(a.output) == ".pvtu") {
        status = writePieces(a, mesh, tWrite, bytesWritten);
        if (status) return status;
    } else {
    // The temporary file beside the output: named by rank 0, renamed by it at the end.
    std::unique_ptr<AtomicOutput> out;
    std::string temp;
    status = together([&] {
        if (rank == 0) {
            out = std::make_unique<AtomicOutput>(a.output);
            temp = out->tempPath();
        }
    });
    if (status) return status;
    int length = int(temp.size());
    MPI_Bcast(&length, 1, MPI_INT, 0, MPI_COMM_WORLD);
    temp.resize(std::size_t(length));
    MPI_Bcast(temp.data(), length, MPI_CHAR, 0, MPI_COMM_WORLD);

    status = together([&] {
        const auto t = Clock::now();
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
            throw RuntimeError(fileMessage(a.output, "cannot create the HDF5 file (parallel HDF5, MPI-IO)"));
        }
        try {
            detail::writeVtkHdfPartition(file, mesh, parts, wo, dxpl, a.output);
        } catch (...) {
            H5Pclose(dxpl);
            H5Fclose(file);
            throw;
        }
        H5Pclose(dxpl);
        if (H5Fclose(file) < 0) throw RuntimeError(fileMessage(a.output, "HDF5 failed to close the file (disk full?)"));
        bytesWritten = (long long)(mesh.points.size() * 4 + mesh.values.size() * 9 + mesh.cellLevel.size() * 2) +
                       (long long)(mesh.cellCount() * mesh.nodesPerCell + mesh.cellCount() + 1) * (parts.wideIds ? 8 : 4);
        tWrite = since(t);
    });
    if (status) return status;
    status = together([&] {
        if (rank == 0) out->commit();
    });
    if (status) return status;
    }

    // Figures, gathered on rank 0.
    const double seconds = since(t0);
    const auto sec = gather(seconds), read = gather(tRead), build = gather(tMesh), write = gather(tWrite);
    const auto peak = gather(peakRss()), inBytes = gather(bytesRead), outBytes = gather(bytesWritten);
    const auto blocks = gather((long long)pick.size());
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
        for (int r = 0; r < ranks; ++r)
            perRank.push_back({{"rank", r}, {"blocks", blocks[std::size_t(r)]}, {"nodes", nodes[std::size_t(r)]}, {"cells", cells[std::size_t(r)]},
                               {"seconds", sec[std::size_t(r)]}, {"seconds_read", read[std::size_t(r)]}, {"seconds_mesh", build[std::size_t(r)]},
                               {"seconds_write", write[std::size_t(r)]}, {"bytes_read", inBytes[std::size_t(r)]},
                               {"bytes_written", outBytes[std::size_t(r)]}, {"peak_rss_bytes", peak[std::size_t(r)]}, {"halo_bytes", 0}});
        const json j = {{"input", a.input},
                        {"output", a.output},
                        {"ranks", ranks},
                        {"partition", "Morton order of the blocks, equal work"},
                        {"blocks", (long long)layout.blocks.size()},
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
    cmd->add_option("-o,--output", a.output, "Output .vtkhdf (VTKHDF 1.0 UnstructuredGrid, one partition per rank) or .pvtu "
                                              "(one OUT_RANK.vtu piece per rank, raw binary)")->required();
    cmd->add_option("--cells", a.cells, "voxel (one VTK_VOXEL per leaf cell) or tetra (six VTK_TETRA per leaf cell) (default voxel)");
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
