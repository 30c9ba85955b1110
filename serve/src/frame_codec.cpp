// Channel names and bits, the loopback check, and frames as serve.proto messages.
#include "frame_codec.h"

#include <bit>
#include <cstring>

#include "synmov_serve/v1/serve.pb.h"

namespace synmov::serve {

namespace pb = synmov::serve::v1;

namespace {
constexpr const char* kChannelNames[] = {"rgb", "depth", "ids", "labels", "calibration"};
}  // namespace

std::vector<std::string> channel_names(ChannelBits bits) {
  std::vector<std::string> out;
  for (unsigned i = 0; i < 5; ++i)
    if (bits & (1u << i)) out.emplace_back(kChannelNames[i]);
  return out;
}

ChannelBits channel_bits(const std::vector<std::string>& names) {
  ChannelBits bits = 0;
  for (const std::string& n : names) {
    bool known = false;
    for (unsigned i = 0; i < 5; ++i)
      if (n == kChannelNames[i]) bits |= 1u << i, known = true;
    if (!known)
      throw Error("unknown channel '" + n + "' (known: rgb, depth, ids, labels, calibration)");
  }
  return bits;
}

ChannelMask render_channels(ChannelBits bits) {
  ChannelMask m = 0;
  if (bits & kServeRgb) m |= kChannelRgb;
  if (bits & kServeDepth) m |= kChannelDepth;
  if (bits & kServeIds) m |= kChannelInstance;
  if (bits & kServeLabels) m |= kChannelLabels;
  return m;
}

bool is_loopback_address(const std::string& listen) {
  std::string host;
  if (!listen.empty() && listen[0] == '[') {
    const auto close = listen.find(']');
    if (close == std::string::npos) return false;
    host = listen.substr(1, close - 1);
  } else {
    const auto colon = listen.rfind(':');
    host = colon == std::string::npos ? listen : listen.substr(0, colon);
  }
  if (host == "localhost" || host == "::1") return true;
  // 127.0.0.0/8: four decimal parts, the first 127.
  int parts[4], n = 0;
  std::size_t i = 0;
  while (n < 4) {
    std::size_t j = i;
    while (j < host.size() && host[j] >= '0' && host[j] <= '9' && j - i < 3) ++j;
    if (j == i) return false;
    parts[n++] = std::stoi(host.substr(i, j - i));
    if (parts[n - 1] > 255) return false;
    if (n < 4) {
      if (j >= host.size() || host[j] != '.') return false;
      i = j + 1;
    } else if (j != host.size()) {
      return false;
    }
  }
  return parts[0] == 127;
}

namespace {

static_assert(std::endian::native == std::endian::little,
              "serve.proto images are little-endian; this build would need a byte swap");

template <class T>
void put_image(pb::Image* out, const Image<T>& img, pb::DType dtype) {
  out->set_width(img.width);
  out->set_height(img.height);
  out->set_channels(img.channels);
  out->set_dtype(dtype);
  out->set_data(reinterpret_cast<const char*>(img.pixels.data()), img.pixels.size() * sizeof(T));
}

}  // namespace

std::string encode_frame(const FrameMeta& meta, const FrameBuffers& fb, ChannelBits bits) {
  pb::ViewMessage msg;
  pb::Frame* f = msg.mutable_frame();
  f->set_frame(meta.frame);
  f->set_time(meta.time);
  f->set_camera(meta.camera->id);
  if (bits & kServeRgb) put_image(f->mutable_rgb(), fb.rgb, pb::UINT8);
  if (bits & kServeDepth) put_image(f->mutable_depth(), fb.depth, pb::FLOAT32);
  if (bits & kServeIds) put_image(f->mutable_ids(), fb.instance, pb::UINT16);
  if (bits & kServeLabels) put_image(f->mutable_labels(), fb.labels, pb::UINT8);
  if (bits & kServeCalibration) {
    const Camera& c = *meta.camera;
    pb::Calibration* k = f->mutable_calibration();
    k->set_fx(c.fx);
    k->set_fy(c.fy);
    k->set_cx(c.cx);
    k->set_cy(c.cy);
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) k->add_r(c.R[col][r]);  // glm: R[column][row]
    for (int i = 0; i < 3; ++i) k->add_t(c.t[i]);
    for (double d : c.distortion) k->add_distortion(d);
    k->set_pan(meta.pose.pan);
    k->set_tilt(meta.pose.tilt);
    k->set_zoom(meta.pose.zoom);
    k->set_moved(meta.moved);
  }
  std::string bytes;
  msg.SerializeToString(&bytes);
  return bytes;
}

}  // namespace synmov::serve
