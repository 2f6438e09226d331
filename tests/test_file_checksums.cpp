// The one SHA-256 the project has (crater/files/sha256.hpp) against FIPS 180-2's published digests,
// fed whole and in uneven pieces, and file_sha256 on a file longer than its 1 MiB read buffer.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "crater/files/file_sha256.hpp"
#include "crater/files/sha256.hpp"

namespace {

namespace fs = std::filesystem;

std::string digest_of(const std::string& bytes, std::size_t piece) {
  crater::io::Sha256 hash;
  for (std::size_t at = 0; at < bytes.size(); at += piece) {
    hash.update(std::string_view(bytes).substr(at, piece));
  }
  return hash.hex_digest();
}

// FIPS 180-2, appendix B: one block, two blocks, a million 'a's.
const std::string kTwoBlocks = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
const std::string kMillionA(1000000, 'a');

TEST(Sha256, GivesThePublishedDigests) {
  EXPECT_EQ(digest_of("", 1), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(digest_of("abc", 3),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(digest_of(kTwoBlocks, kTwoBlocks.size()),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(digest_of(kMillionA, kMillionA.size()),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, PiecesGiveTheDigestOfTheWhole) {
  // 7 and 1000 do not divide the 64-byte block: pieces straddle the blocks.
  EXPECT_EQ(digest_of(kTwoBlocks, 7), digest_of(kTwoBlocks, kTwoBlocks.size()));
  EXPECT_EQ(digest_of(kMillionA, 1000),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(FileSha256, ReadsAFileLongerThanItsBuffer) {
  const fs::path path = fs::temp_directory_path() / "crater_test_file_checksums.bin";
  std::string bytes;
  for (int i = 0; i < 3; ++i) bytes += kMillionA + std::string(123457, char('b' + i));
  std::ofstream(path, std::ios::binary) << bytes;
  EXPECT_EQ(crater::io::file_sha256(path), digest_of(bytes, bytes.size()));
  fs::remove(path);
}

TEST(FileSha256, NamesTheFileItCannotRead) {
  const fs::path missing = fs::temp_directory_path() / "crater_test_no_such_file.h5";
  try {
    crater::io::file_sha256(missing);
    FAIL() << "a missing file was checksummed";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(missing.string()), std::string::npos) << error.what();
  }
}

}  // namespace
