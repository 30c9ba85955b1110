// synmov render: image and file output (atomic), image input, colour-coded ids.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
#include "synmov/base/image.h"

namespace synmov {
// Image and file output. Every writer writes to ".<name>.tmp-<pid><ext>" in the same folder,
// flushes it to disk (fsync), renames it over `path` and syncs the folder, so `path` only ever
// holds a complete file, even after kill -9 or a power cut; a failure never leaves a half-written
// file under a final name. Errors throw Error naming the file.

/// 8-bit PNG with 1, 3 or 4 channels.
void write_png(const std::filesystem::path& path, const Image<std::uint8_t>& img);
/// Baseline JPEG through OpenImageIO (libjpeg-turbo), 8-bit, 1 or 3 channels, quality in
/// [1, 100]. Lossy, but the same image gives the same bytes: libjpeg-turbo's default integer DCT
/// gives the same coefficients on every SIMD path.
void write_jpeg(const std::filesystem::path& path, const Image<std::uint8_t>& img, int quality);
/// 8-bit Windows BMP (CDnet's ROI.bmp), 1 or 3 channels.
void write_bmp(const std::filesystem::path& path, const Image<std::uint8_t>& img);
/// 16-bit single-channel PNG (instance and object ids).
void write_png16(const std::filesystem::path& path, const Image<std::uint16_t>& img);
/// Extra string attributes of an image file's header (name, value), written in this order.
using ImageAttributes = std::vector<std::pair<std::string, std::string>>;
/// OpenEXR, float32, ZIP compression, 1 channel named "Y" or 3 channels "R,G,B": the names
/// OpenCV's cv2.imread reads (it returns zeros for a lone "Z" channel), read unchanged by
/// OpenImageIO and OpenEXR too. No timestamp: the same image gives the same bytes.
void write_exr(const std::filesystem::path& path, const Image<float>& img,
               const ImageAttributes& attributes = {});
/// NumPy .npy (format 1.0), little-endian, C order, shape (height, width) for one channel or
/// (height, width, channels): numpy.load reads it as float32 / uint8 / uint16.
void write_npy(const std::filesystem::path& path, const Image<float>& img);
void write_npy(const std::filesystem::path& path, const Image<std::uint8_t>& img);
void write_npy(const std::filesystem::path& path, const Image<std::uint16_t>& img);
/// Checks that a PNG file is whole before a decoder sees it: the signature, then chunk after
/// chunk (length, type, data, CRC) up to IEND within the file. Throws Error "<path>: cannot
/// read image: truncated PNG: ..." naming the chunk and byte where it ends early. (libpng's
/// error path for a file that ends early is a longjmp through OpenImageIO that leaks; and the
/// message says more.) Files that are not PNG (no signature) pass: their decoder judges them.
void check_png_complete(const std::filesystem::path& path);
/// Reads an image as 8-bit / 16-bit / float (any format OpenImageIO reads; a PNG is checked by
/// check_png_complete first). Throws Error.
Image<std::uint8_t> read_image8(const std::filesystem::path& path);
Image<std::uint16_t> read_image16(const std::filesystem::path& path);
Image<float> read_imagef(const std::filesystem::path& path);
/// Writes bytes atomically (temporary then rename).
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);
/// True when `file_name` (no folder) is a writer's temporary, ".<name>.tmp-<pid>[.<ext>]": what
/// a process killed mid-write leaves behind. Sets *pid to the writer's process id when given.
/// Temporaries start with '.' and ids cannot (synmov::id_problem), so no output is one.
bool is_temporary_name(std::string_view file_name, int* pid = nullptr);
/// A distinct, stable colour for an id (0 = black), for colour-coded id images.
std::array<std::uint8_t, 3> id_colour(std::uint32_t id);
/// Colour-codes an id image for people to look at.
Image<std::uint8_t> colourise_ids(const Image<std::uint16_t>& ids);

}  // namespace synmov
