// The VTK writers live alone in this file: VTK headers are slow to compile.
#include <vtkAlgorithm.h>
#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkFloatArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkTypeInt32Array.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>
#include <vtkZLibDataCompressor.h>
#include <zlib.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <vector>

#include "wavamr/error.h"
#include "wavamr/atomic_file.h"
#include "wavamr/io/vtk_mesh.h"
#include "vtk_messages.h"

namespace wavamr {

bool isVtkMeshPath(const std::string& path) {
    const std::string e = extensionOf(path);
    return e == ".vtu" || e == ".vtk";
}

namespace {

/// VTK's legacy writer, writing through a file buffer owned here. VTK's own
/// CloseVTKFile deletes its ofstream without looking at the last flush, so a
/// disk that filled while the last buffered bytes (up to the buffer's 8 KiB)
/// went out was not noticed; this buffer is closed by closeChecked, which
/// reports that flush.
class CheckedLegacyWriter : public vtkUnstructuredGridWriter {
public:
    static CheckedLegacyWriter* New() {
        auto* w = new CheckedLegacyWriter;
        w->InitializeObjectBase();
        return w;
    }
    vtkTypeMacro(CheckedLegacyWriter, vtkUnstructuredGridWriter);
    /// Flushes and closes the file. @return false (errno set by the failed
    /// write(2) or close(2)) when that fails or the file was never opened.
    bool closeChecked() {
        if (!buf_.is_open()) return false;
        errno = 0;
        return buf_.close() != nullptr;
    }
protected:
    ostream* OpenVTKFile() override {
        if (!GetFileName() || !buf_.open(GetFileName(), std::ios::out | std::ios::binary | std::ios::trunc)) {
            SetErrorCode(vtkErrorCode::CannotOpenFileError);
            return nullptr;
        }
        return new std::ostream(&buf_);  // VTK deletes the stream, not the buffer
    }
private:
    std::filebuf buf_;
};

/// Wraps a buffer we own in a VTK array without copying (save = 1: VTK never frees it).
template <class VtkArray, class T>
vtkSmartPointer<VtkArray> wrap(const std::vector<T>& v, int components, const char* name) {
    auto a = vtkSmartPointer<VtkArray>::New();
    a->SetNumberOfComponents(components);
    a->SetArray(const_cast<T*>(v.data()), vtkIdType(v.size()), 1);
    if (name) a->SetName(name);
    return a;
}

/// The grid over the mesh's arrays; @p offsets32 / @p offsets64 receive the
/// offsets array (ours, so that it lives as long as the grid is written).
vtkSmartPointer<vtkUnstructuredGrid> makeGrid(const CellMesh& m, std::vector<std::int32_t>& offsets32,
                                              std::vector<long long>& offsets64) {
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    vtkNew<vtkPoints> points;
    points->SetData(wrap<vtkFloatArray>(m.points, 3, nullptr));
    grid->SetPoints(points);

    const std::int64_t cells = m.cellCount();
    vtkNew<vtkCellArray> cellArray;
    if (m.wideIds()) {
        offsets64.resize(std::size_t(cells + 1));
        for (std::int64_t c = 0; c <= cells; ++c) offsets64[std::size_t(c)] = c * m.nodesPerCell;
        cellArray->SetData(wrap<vtkTypeInt64Array>(offsets64, 1, nullptr), wrap<vtkTypeInt64Array>(m.conn64, 1, nullptr));
    } else {
        offsets32.resize(std::size_t(cells + 1));
        for (std::int64_t c = 0; c <= cells; ++c) offsets32[std::size_t(c)] = std::int32_t(c * m.nodesPerCell);
        cellArray->SetData(wrap<vtkTypeInt32Array>(offsets32, 1, nullptr), wrap<vtkTypeInt32Array>(m.conn32, 1, nullptr));
    }
    grid->SetCells(int(m.cellType), cellArray);

    grid->GetPointData()->AddArray(wrap<vtkDoubleArray>(m.values, 1, m.fieldName.c_str()));
    grid->GetPointData()->SetActiveScalars(m.fieldName.c_str());
    grid->GetPointData()->AddArray(wrap<vtkUnsignedCharArray>(m.nodeLevel, 1, "level"));
    grid->GetCellData()->AddArray(wrap<vtkUnsignedCharArray>(m.cellLevel, 1, "level"));
    return grid;
}

/// zlib compression of VTK's blocks on all cores (the writer compresses one
/// block after another). Each block is cut into fixed slices deflated
/// independently (raw deflate, Z_SYNC_FLUSH between slices, as pigz does) and
/// joined into one standard zlib stream (header, slices, combined Adler-32), so
/// any zlib reader decodes it and the output does not depend on the thread
/// count. It keeps vtkZLibDataCompressor's class name (no vtkTypeMacro), which
/// the file records as the compressor.
class ParallelZlibCompressor : public vtkZLibDataCompressor {
public:
    static constexpr std::size_t kSlice = std::size_t(256) << 10;
    /// Block size to give the writer: several slices per block.
    static constexpr std::size_t kBlock = 16 * kSlice;

    static vtkSmartPointer<ParallelZlibCompressor> make() {
        auto* p = new ParallelZlibCompressor;
        p->InitializeObjectBase();
        return vtkSmartPointer<ParallelZlibCompressor>::Take(p);
    }
    size_t GetMaximumCompressionSpace(size_t size) override {
        const std::size_t slices = (size + kSlice - 1) / kSlice;
        return compressBound(uLong(size)) + slices * 16 + 16;
    }

protected:
    size_t CompressBuffer(unsigned char const* in, size_t n, unsigned char* out, size_t space) override {
        const std::size_t slices = (n + kSlice - 1) / kSlice;
        if (slices <= 1) return vtkZLibDataCompressor::CompressBuffer(in, n, out, space);
        const int level = this->CompressionLevel;
        std::vector<std::vector<unsigned char>> parts(slices);
        std::vector<uLong> adler(slices), length(slices);
        std::atomic<bool> failed{false};
        parallelFor(0, std::int64_t(slices), [&](std::int64_t k) {
            const std::size_t lo = std::size_t(k) * kSlice, len = std::min(kSlice, n - lo);
            const bool last = std::size_t(k) + 1 == slices;
            z_stream z{};
            if (deflateInit2(&z, level, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
                failed = true;
                return;
            }
            auto& buf = parts[std::size_t(k)];
            buf.resize(deflateBound(&z, uLong(len)) + 16);
            z.next_in = const_cast<Bytef*>(in + lo);
            z.avail_in = uInt(len);
            z.next_out = buf.data();
            z.avail_out = uInt(buf.size());
            const int rc = deflate(&z, last ? Z_FINISH : Z_SYNC_FLUSH);
            if ((last && rc != Z_STREAM_END) || (!last && (rc != Z_OK || z.avail_in != 0))) failed = true;
            buf.resize(buf.size() - z.avail_out);
            deflateEnd(&z);
            adler[std::size_t(k)] = adler32(adler32(0L, Z_NULL, 0), in + lo, uInt(len));
            length[std::size_t(k)] = uLong(len);
        });
        if (failed) return 0;
        std::size_t total = 2 + 4;
        for (const auto& p : parts) total += p.size();
        if (total > space) return 0;
        // zlib header: deflate, 32 KiB window; FLEVEL is informative only.
        const unsigned cmf = 0x78, flevel = level <= 1 ? 0 : level <= 5 ? 1 : level == 6 ? 2 : 3;
        unsigned flg = flevel << 6;
        flg += 31 - (cmf * 256 + flg) % 31;
        std::size_t at = 0;
        out[at++] = static_cast<unsigned char>(cmf);
        out[at++] = static_cast<unsigned char>(flg);
        uLong sum = adler[0];
        for (std::size_t k = 0; k < slices; ++k) {
            std::memcpy(out + at, parts[k].data(), parts[k].size());
            at += parts[k].size();
            if (k > 0) sum = adler32_combine(sum, adler[k], z_off_t(length[k]));
        }
        for (int b = 3; b >= 0; --b) out[at++] = static_cast<unsigned char>((sum >> (8 * b)) & 0xff);
        return at;
    }
};

/// The writer's progress events and the caller's answer: a stop aborts the
/// writer (VTK's AbortExecute), and writeVtkMesh then throws "interrupted"
/// (an exception must not cross VTK's frames).
struct ProgressState {
    const ProgressCallback* callback = nullptr;
    bool stop = false;
};

void progressCallback(vtkObject* caller, unsigned long, void* clientData, void* callData) {
    auto* s = static_cast<ProgressState*>(clientData);
    if (s->stop || !*s->callback) return;
    if ((*s->callback)(100.0 * *static_cast<double*>(callData))) {
        s->stop = true;
        if (auto* alg = vtkAlgorithm::SafeDownCast(caller)) alg->SetAbortExecute(1);
    }
}

void checkMesh(const std::string& path, const CellMesh& m) {
    const std::int64_t conn = m.wideIds() ? std::int64_t(m.conn64.size()) : std::int64_t(m.conn32.size());
    if (std::int64_t(m.points.size()) != 3 * m.nodeCount() || std::int64_t(m.nodeLevel.size()) != m.nodeCount() ||
        conn != m.cellCount() * m.nodesPerCell)
        throw RuntimeError(fileMessage(path, "inconsistent mesh arrays"));
}

}  // namespace

void writeVtkMesh(const std::string& path, const CellMesh& mesh, const VtkWriteOptions& options) {
    const std::string ext = extensionOf(path);
    if (ext != ".vtu" && ext != ".vtk")
        throw InputError(fileMessage(path, "unknown VTK mesh extension '" + ext + "' (expected .vtu or .vtk)"));
    checkMesh(path, mesh);
    AtomicOutput out(path);
    std::vector<std::int32_t> offsets32;
    std::vector<long long> offsets64;
    vtkSmartPointer<vtkUnstructuredGrid> grid = makeGrid(mesh, offsets32, offsets64);

    vtkNew<vtkCallbackCommand> progress;
    progress->SetCallback(progressCallback);
    ProgressState state;
    state.callback = &options.progress;
    progress->SetClientData(&state);

    int ok = 0;
    unsigned long error = 0;
    VtkMessages messages;
    errno = 0;
    int err = 0;
    if (ext == ".vtu") {
        vtkNew<vtkXMLUnstructuredGridWriter> w;
        w->SetFileName(out.tempPath().c_str());
        w->SetInputData(grid);
        w->SetDataModeToAppended();
        w->EncodeAppendedDataOff();
        w->SetHeaderTypeToUInt64();
        if (!mesh.wideIds()) w->SetIdTypeToInt32();
        switch (options.compression) {
            case VtkCompression::Zlib:
                w->SetCompressor(ParallelZlibCompressor::make());
                w->SetBlockSize(ParallelZlibCompressor::kBlock);
                break;
            case VtkCompression::Lz4: w->SetCompressorTypeToLZ4(); break;
            case VtkCompression::None: w->SetCompressorTypeToNone(); break;
        }
        if (options.compression != VtkCompression::None && options.compressionLevel > 0)
            w->SetCompressionLevel(options.compressionLevel);
        if (options.progress) w->AddObserver(vtkCommand::ProgressEvent, progress);
        ok = w->Write();
        err = errno;
        error = w->GetErrorCode();
    } else {
        vtkNew<CheckedLegacyWriter> w;
        w->SetFileName(out.tempPath().c_str());
        w->SetInputData(grid);
        w->SetFileTypeToBinary();
        // Legacy 4.2 (32-bit cell arrays) is read by every VTK-based tool and is
        // half the size of 5.1 (64-bit offsets and connectivity); 5.1 only
        // when the ids need 64 bits.
        if (!mesh.wideIds()) w->SetFileVersion(vtkUnstructuredGridWriter::VTK_LEGACY_READER_VERSION_4_2);
        if (options.progress) w->AddObserver(vtkCommand::ProgressEvent, progress);
        ok = w->Write();
        err = errno;
        error = w->GetErrorCode();
        if (ok && error == vtkErrorCode::NoError && !w->closeChecked()) {
            err = errno;
            error = vtkErrorCode::OutOfDiskSpaceError;  // the last flush failed (the cause in errno)
        }
    }
    if (state.stop) throw RuntimeError("interrupted");  // out removes the temporary
    if (!ok || error != vtkErrorCode::NoError) out.fail(vtkWriteFailure(error, err, messages.firstError()));
    out.commit();
}

}  // namespace wavamr
