// A minimal PNG decoder for tests that look at screenshots: 8-bit grey, RGB
// or RGBA, not interlaced (what headless Chromium writes). zlib inflates;
// this file only walks the chunks and undoes the per-row filters (PNG spec
// section 9). Anything else is refused with a message, never guessed at.
#ifndef CIRCUMPLEX_TESTS_CLIENT_PNG_IMAGE_H_
#define CIRCUMPLEX_TESTS_CLIENT_PNG_IMAGE_H_

#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace circumplex::testing {

struct Rgb {
  int r = 0, g = 0, b = 0;
};

struct PngImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width x height x 3, row-major from the top
  Rgb At(int x, int y) const {
    const size_t i = (static_cast<size_t>(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

namespace png_detail {
inline uint32_t BigEndian32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}
inline int Paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}
}  // namespace png_detail

// Decodes `bytes` into `out`; returns "" on success, else the reason.
inline std::string DecodePng(const std::string& bytes, PngImage* out) {
  using png_detail::BigEndian32;
  static const uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  if (bytes.size() < 8 || std::memcmp(data, kSignature, 8) != 0) return "not a PNG signature";
  size_t pos = 8;
  int bit_depth = 0, color_type = -1, interlace = 0;
  std::vector<uint8_t> idat;
  bool ended = false;
  while (pos + 12 <= bytes.size() && !ended) {
    const uint32_t length = BigEndian32(data + pos);
    const std::string type(bytes.data() + pos + 4, 4);
    if (length > bytes.size() - pos - 12) return "chunk " + type + " runs past the end";
    const uint8_t* body = data + pos + 8;
    if (type == "IHDR") {
      if (length != 13) return "bad IHDR length";
      out->width = static_cast<int>(BigEndian32(body));
      out->height = static_cast<int>(BigEndian32(body + 4));
      bit_depth = body[8];
      color_type = body[9];
      interlace = body[12];
    } else if (type == "IDAT") {
      idat.insert(idat.end(), body, body + length);
    } else if (type == "IEND") {
      ended = true;
    }
    pos += 12 + length;
  }
  if (!ended) return "no IEND chunk";
  if (bit_depth != 8 || interlace != 0) return "only 8-bit, non-interlaced PNGs are supported";
  int channels = 0;
  switch (color_type) {
    case 0: channels = 1; break;
    case 2: channels = 3; break;
    case 6: channels = 4; break;
    default: return "unsupported colour type " + std::to_string(color_type);
  }
  if (out->width <= 0 || out->height <= 0 || out->width > 16384 || out->height > 16384) {
    return "implausible size";
  }
  const size_t stride = static_cast<size_t>(out->width) * channels;
  std::vector<uint8_t> raw((stride + 1) * out->height);
  uLongf raw_size = raw.size();
  if (uncompress(raw.data(), &raw_size, idat.data(), idat.size()) != Z_OK ||
      raw_size != raw.size()) {
    return "IDAT does not inflate to the image size";
  }
  std::vector<uint8_t> pixels(stride * out->height);
  for (int y = 0; y < out->height; ++y) {
    const uint8_t filter = raw[y * (stride + 1)];
    const uint8_t* in = &raw[y * (stride + 1) + 1];
    uint8_t* row = &pixels[y * stride];
    const uint8_t* up = y > 0 ? &pixels[(y - 1) * stride] : nullptr;
    for (size_t i = 0; i < stride; ++i) {
      const int a = i >= static_cast<size_t>(channels) ? row[i - channels] : 0;
      const int b = up ? up[i] : 0;
      const int c = (up && i >= static_cast<size_t>(channels)) ? up[i - channels] : 0;
      int v = in[i];
      switch (filter) {
        case 0: break;
        case 1: v += a; break;
        case 2: v += b; break;
        case 3: v += (a + b) / 2; break;
        case 4: v += png_detail::Paeth(a, b, c); break;
        default: return "bad filter type in row " + std::to_string(y);
      }
      row[i] = static_cast<uint8_t>(v);
    }
  }
  out->rgb.resize(static_cast<size_t>(out->width) * out->height * 3);
  for (size_t p = 0; p < static_cast<size_t>(out->width) * out->height; ++p) {
    for (int k = 0; k < 3; ++k) {
      const uint8_t v = pixels[p * channels + (channels == 1 ? 0 : k)];
      // Alpha over white, as a browser shows a transparent image.
      if (channels == 4) {
        const int alpha = pixels[p * channels + 3];
        out->rgb[p * 3 + k] = static_cast<uint8_t>((v * alpha + 255 * (255 - alpha)) / 255);
      } else {
        out->rgb[p * 3 + k] = v;
      }
    }
  }
  return "";
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_CLIENT_PNG_IMAGE_H_
