#include "wavamr/render/png.h"

#include <png.h>
#include <sys/stat.h>

#include <csetjmp>
#include <cstdio>
#include <memory>

#include "wavamr/error.h"
#include "wavamr/atomic_file.h"

namespace wavamr {

namespace {
struct FileCloser {
    void operator()(std::FILE* f) const {
        if (f) std::fclose(f);
    }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

// libpng reports errors through longjmp unless given handlers; ours record
// the message and longjmp back into the function that set the jump buffer.
struct ErrorState {
    char message[512] = "";
    bool failedWrite = false;
};

void writeToFile(png_structp png, png_bytep data, png_size_t n) {
    auto* f = static_cast<CheckedFile*>(png_get_io_ptr(png));
    auto* st = static_cast<ErrorState*>(png_get_error_ptr(png));
    try {
        f->write(data, n);
    } catch (const std::exception& e) {
        st->failedWrite = true;
        std::snprintf(st->message, sizeof st->message, "%s", e.what());
    }
    if (st->failedWrite) png_longjmp(png, 1);  // outside the handler: no exception object skipped
}
void onError(png_structp png, png_const_charp msg) {
    auto* st = static_cast<ErrorState*>(png_get_error_ptr(png));
    std::snprintf(st->message, sizeof st->message, "%s", msg);
    png_longjmp(png, 1);
}
void onWarning(png_structp, png_const_charp) {}
}  // namespace

void writePng(const std::string& path, const PixelImage& image) {
    if (image.width < 1 || image.height < 1) throw InputError(fileMessage(path, "cannot write an empty image"));
    int colorType = PNG_COLOR_TYPE_RGB;
    switch (image.channels) {
        case 1: colorType = PNG_COLOR_TYPE_GRAY; break;
        case 2: colorType = PNG_COLOR_TYPE_GRAY_ALPHA; break;
        case 3: colorType = PNG_COLOR_TYPE_RGB; break;
        case 4: colorType = PNG_COLOR_TYPE_RGB_ALPHA; break;
        default: throw InputError(fileMessage(path, "images have 1 to 4 channels"));
    }
    AtomicOutput out(path);
    {
        CheckedFile f(out.tempPath(), path);
        ErrorState st;
        png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &st, onError, onWarning);
        png_infop info = png ? png_create_info_struct(png) : nullptr;
        if (!png || !info) {
            png_destroy_write_struct(&png, &info);
            throw RuntimeError(fileMessage(path, "libpng could not start"));
        }
        if (setjmp(png_jmpbuf(png))) {
            png_destroy_write_struct(&png, &info);
            if (st.failedWrite) throw RuntimeError(st.message);  // already "PATH: cannot write the file: CAUSE"
            throw RuntimeError(fileMessage(path, std::string("writing the PNG failed: ") + st.message));
        }
        // Our own write functions, so that every write is checked: a failed
        // one becomes png_error (a longjmp back here) with the system's cause.
        png_set_write_fn(png, &f, writeToFile, [](png_structp) {});
        png_set_IHDR(png, info, png_uint_32(image.width), png_uint_32(image.height), 8, colorType, PNG_INTERLACE_NONE,
                     PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
        png_write_info(png, info);
        const std::size_t stride = std::size_t(image.width) * std::size_t(image.channels);
        for (int y = 0; y < image.height; ++y)
            png_write_row(png, const_cast<png_bytep>(&image.pixels[std::size_t(y) * stride]));
        png_write_end(png, nullptr);
        png_destroy_write_struct(&png, &info);
        f.close();
    }
    out.commit();
}

PixelImage readPng(const std::string& path) {
    struct stat fileStat {};
    if (::stat(path.c_str(), &fileStat) != 0) throw InputError(fileMessage(path, "cannot open the file (missing)"));
    if (!S_ISREG(fileStat.st_mode)) throw InputError(fileMessage(path, "not a regular file"));  // a FIFO would block fopen
    File f(std::fopen(path.c_str(), "rb"));
    if (!f) throw InputError(fileMessage(path, "cannot open the file"));
    png_byte sig[8];
    if (std::fread(sig, 1, 8, f.get()) != 8 || png_sig_cmp(sig, 0, 8) != 0)
        throw InputError(fileMessage(path, "not a PNG file"));
    ErrorState st;
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &st, onError, onWarning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) {
        png_destroy_read_struct(&png, &info, nullptr);
        throw RuntimeError(fileMessage(path, "libpng could not start"));
    }
    PixelImage img;
    std::vector<png_bytep> rows;  // before setjmp: a longjmp must not skip destructors
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, nullptr);
        throw InputError(fileMessage(path, std::string("corrupt or truncated PNG: ") + st.message));
    }
    png_init_io(png, f.get());
    png_set_sig_bytes(png, 8);
    png_read_info(png, info);
    const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
    // Checked before any row is allocated: at most 2^26 pixels (8192 x 8192),
    // and no more than deflate could have packed into the file (1:1032).
    const std::uint64_t pixels = std::uint64_t(w) * std::uint64_t(h);
    if (w > 65536 || h > 65536 || pixels > (std::uint64_t(1) << 26)) {
        png_destroy_read_struct(&png, &info, nullptr);
        throw InputError(fileMessage(path, "the PNG header declares " + std::to_string(w) + " x " + std::to_string(h) +
                                               " pixels (at most 2^26 pixels, 65536 on a side)"));
    }
    if (pixels > 1100 * std::uint64_t(fileStat.st_size) + 4096) {
        png_destroy_read_struct(&png, &info, nullptr);
        throw InputError(fileMessage(path, "truncated: the PNG header declares " + std::to_string(w) + " x " + std::to_string(h) +
                                               " pixels, more than its " + std::to_string(fileStat.st_size) + " bytes can hold"));
    }
    png_set_expand(png);     // palette -> RGB, gray < 8 bit -> 8 bit, tRNS -> alpha
    png_set_strip_16(png);
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    img.width = int(w);
    img.height = int(h);
    img.channels = int(png_get_channels(png, info));
    const std::size_t rowBytes = png_get_rowbytes(png, info);
    if (rowBytes != std::size_t(w) * std::size_t(img.channels)) {
        png_destroy_read_struct(&png, &info, nullptr);
        throw InputError(fileMessage(path, "unsupported PNG layout"));
    }
    img.pixels.resize(rowBytes * h);
    rows.resize(h);
    for (png_uint_32 y = 0; y < h; ++y) rows[y] = &img.pixels[y * rowBytes];
    png_read_image(png, rows.data());
    png_read_end(png, nullptr);
    png_destroy_read_struct(&png, &info, nullptr);
    return img;
}

}  // namespace wavamr
