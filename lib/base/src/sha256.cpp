// SHA-256 of raw buffers for the golden checks, from OpenSSL's EVP interface (a well-kept
// library rather than a hand-written digest).
#include <openssl/evp.h>

#include <cstdio>

#include "synmov/base.h"

namespace synmov {

std::string sha256_hex(std::span<const std::uint8_t> bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &len, EVP_sha256(), nullptr) != 1 || len != 32)
    throw Error("sha256_hex: OpenSSL EVP_Digest failed");
  char out[65];
  for (unsigned i = 0; i < 32; ++i) std::snprintf(out + 2 * i, 3, "%02x", digest[i]);
  return std::string(out, 64);
}

}  // namespace synmov
