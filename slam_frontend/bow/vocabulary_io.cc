// Vocabulary file format (little-endian), version 1:
//   char[9]  "DCSLAMVOC"
//   u32      format version
//   u32 k, u32 L, u64 training images, u64 training descriptors
//   u32      node count, then per node (breadth-first, root first):
//            u32 parent (0xFFFFFFFF for the root), u64[4] descriptor,
//            f32 IDF weight (0 for internal nodes),
//            u32 word id (0xFFFFFFFF for internal nodes)
//   u64      FNV-1a 64 of all preceding bytes
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "slam_frontend/bow/vocabulary.h"

namespace dcslam {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the vocabulary format assumes a little-endian host");

constexpr char kMagic[] = "DCSLAMVOC";
constexpr size_t kMagicSize = sizeof(kMagic) - 1;
constexpr size_t kHeaderSize = kMagicSize + 4 + 4 + 4 + 8 + 8 + 4;
constexpr size_t kNodeSize = 4 + 32 + 4 + 4;
constexpr size_t kChecksumSize = 8;

uint64_t Fnv1a64(const char* data, size_t size) {
  uint64_t hash = 0xCBF29CE484222325ull;
  for (size_t i = 0; i < size; ++i) {
    hash ^= static_cast<unsigned char>(data[i]);
    hash *= 0x100000001B3ull;
  }
  return hash;
}

template <typename T>
void Put(std::string* bytes, const T& value) {
  bytes->append(reinterpret_cast<const char*>(&value), sizeof(T));
}

// Reads from a buffer whose size has already been checked.
class Cursor {
 public:
  Cursor(const std::string& bytes, size_t pos) : bytes_(bytes), pos_(pos) {}
  template <typename T>
  T Get() {
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }

 private:
  const std::string& bytes_;
  size_t pos_;
};

std::string ReadWholeFile(const std::string& path) {
  DCSLAM_CHECK(ExistsFile(path), path << ": vocabulary file not found");
  std::ifstream file(path, std::ios::binary);
  DCSLAM_CHECK(file.is_open(), path << ": cannot open vocabulary file");
  std::string bytes((std::istreambuf_iterator<char>(file)),
                    std::istreambuf_iterator<char>());
  DCSLAM_CHECK(!file.bad(), path << ": read error");
  return bytes;
}

}  // namespace

void Vocabulary::Save(const std::string& path) const {
  DCSLAM_CHECK(!empty(), path << ": cannot save an empty vocabulary");
  std::string bytes;
  bytes.reserve(kHeaderSize + NumNodes() * kNodeSize + kChecksumSize);
  bytes.append(kMagic, kMagicSize);
  Put<uint32_t>(&bytes, kFormatVersion);
  Put<uint32_t>(&bytes, branching_factor_);
  Put<uint32_t>(&bytes, depth_);
  Put<uint64_t>(&bytes, num_training_images_);
  Put<uint64_t>(&bytes, num_training_descriptors_);
  Put<uint32_t>(&bytes, static_cast<uint32_t>(NumNodes()));
  for (size_t i = 0; i < NumNodes(); ++i) {
    Put<uint32_t>(&bytes, parents_[i]);
    for (const uint64_t word : descriptors_[i]) Put<uint64_t>(&bytes, word);
    const WordId word = node_words_[i];
    Put<float>(&bytes, word == kInvalidWordId ? 0.f : word_weights_[word]);
    Put<uint32_t>(&bytes, word);
  }
  Put<uint64_t>(&bytes, Fnv1a64(bytes.data(), bytes.size()));
  WriteFileAtomic(path, bytes);
}

Vocabulary Vocabulary::Load(const std::string& path) {
  const std::string bytes = ReadWholeFile(path);
  const size_t size = bytes.size();
  const size_t magic_bytes = std::min(size, kMagicSize);
  DCSLAM_CHECK(std::memcmp(bytes.data(), kMagic, magic_bytes) == 0,
               path << ": not a DC-SLAM vocabulary (wrong magic; expected '"
                    << kMagic << "')");
  DCSLAM_CHECK(size >= kMagicSize + 4,
               path << ": vocabulary file is truncated (" << size
                    << " bytes, shorter than the header)");
  Cursor header(bytes, kMagicSize);
  const uint32_t version = header.Get<uint32_t>();
  DCSLAM_CHECK(version == kFormatVersion,
               path << ": unsupported vocabulary format version " << version
                    << " (this build reads version " << kFormatVersion << ")");
  DCSLAM_CHECK(size >= kHeaderSize + kChecksumSize,
               path << ": vocabulary file is truncated (" << size
                    << " bytes, shorter than the header)");
  Vocabulary voc;
  const uint32_t k = header.Get<uint32_t>();
  const uint32_t depth = header.Get<uint32_t>();
  voc.num_training_images_ = header.Get<uint64_t>();
  voc.num_training_descriptors_ = header.Get<uint64_t>();
  const uint64_t num_nodes = header.Get<uint32_t>();
  const uint64_t expected = kHeaderSize + num_nodes * kNodeSize + kChecksumSize;
  DCSLAM_CHECK(size >= expected, path << ": vocabulary file is truncated ("
                                      << size << " bytes, " << num_nodes
                                      << " nodes need " << expected << ")");
  DCSLAM_CHECK(size == expected, path << ": vocabulary file has "
                                      << size - expected
                                      << " unexpected trailing bytes");
  Cursor checksum(bytes, size - kChecksumSize);
  DCSLAM_CHECK(
      checksum.Get<uint64_t>() == Fnv1a64(bytes.data(), size - kChecksumSize),
      path << ": vocabulary checksum mismatch (file is corrupt)");

  const std::string what = path + ": inconsistent tree: ";
  DCSLAM_CHECK(k >= 2 && k <= 255 && depth >= 1 && depth <= 16,
               what << "k = " << k << ", L = " << depth
                    << " outside k in [2, 255], L in [1, 16]");
  voc.branching_factor_ = static_cast<int>(k);
  voc.depth_ = static_cast<int>(depth);
  voc.parents_.resize(num_nodes);
  voc.descriptors_.resize(num_nodes);
  voc.node_words_.resize(num_nodes);
  std::vector<float> node_weights(num_nodes);
  Cursor nodes(bytes, kHeaderSize);
  for (size_t i = 0; i < num_nodes; ++i) {
    voc.parents_[i] = nodes.Get<uint32_t>();
    for (uint64_t& word : voc.descriptors_[i]) word = nodes.Get<uint64_t>();
    node_weights[i] = nodes.Get<float>();
    voc.node_words_[i] = nodes.Get<uint32_t>();
  }
  voc.BuildIndex(path);
  voc.word_weights_.resize(voc.NumWords());
  for (WordId w = 0; w < voc.NumWords(); ++w) {
    const float weight = node_weights[voc.word_nodes_[w]];
    DCSLAM_CHECK(std::isfinite(weight) && weight >= 0.f,
                 what << "word " << w << " has weight " << weight);
    voc.word_weights_[w] = weight;
  }
  return voc;
}

}  // namespace dcslam
