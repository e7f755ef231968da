#pragma once
// SHA-256 digests of bytes and of files, through OpenSSL's libcrypto (already in the process:
// LibTorch links it), so that hashing the inputs of a run streams at disk speed.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace seqmatchnet {

// An incremental SHA-256: update() any number of times, then hex_digest() once.
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void update(const void* data, size_t size);
  void update(std::string_view bytes) { update(bytes.data(), bytes.size()); }
  // The digest as 64 lower-case hex digits. The object cannot be updated afterwards.
  std::string hex_digest();

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

// sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad".
std::string sha256_hex(std::string_view bytes);

// The SHA-256 of a whole file, read sequentially in large blocks. UserError naming the file
// when it cannot be opened or read.
std::string sha256_file(const std::string& path);

}  // namespace seqmatchnet
