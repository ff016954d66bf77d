#include "shard_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "hash.h"
#include "roadmap/store/fingerprint.h"

namespace roadmap {
namespace {

uint64_t alignUp(uint64_t v) { return (v + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment; }

[[noreturn]] void sysFail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what + ": " + std::strerror(errno));
}

void writeAll(int fd, const std::string& path, const void* data, size_t size, Hasher& hash) {
  hash.update(data, size);
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    ssize_t n = ::write(fd, p, size < (1u << 30) ? size : (1u << 30));
    if (n < 0) {
      if (errno == EINTR) continue;
      sysFail(path, "write");
    }
    p += n;
    size -= static_cast<size_t>(n);
  }
}

std::string describeGrid(const int32_t o[3], const uint32_t d[3]) {
  return "origin (" + std::to_string(o[0]) + "," + std::to_string(o[1]) + "," + std::to_string(o[2]) + ") dims " +
         std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
}

// The header's section fields: a three-section arm of equal counts keeps the first format's zeros.
void putSections(ShardHeader& h, const SectionSampleCounts& c) {
  h.samples_per_section = c[0];
  if (c.size() == 3 && c[1] == c[0] && c[2] == c[0]) return;
  h.section_count = static_cast<uint32_t>(c.size());
  for (int i = 1; i < c.size(); ++i) h.section_samples[i - 1] = c[i];
}

std::string describeSections(const SectionSampleCounts& c) {
  std::string out = std::to_string(c.size()) + " sections of ";
  for (int i = 0; i < c.size(); ++i) out += (i ? " x " : "") + std::to_string(c[i]);
  return out + " samples";
}

}  // namespace

SectionSampleCounts sectionSampleCounts(const SampleSet& samples) {
  SectionSampleCounts c;
  for (int i = 0; i < samples.sectionCount(); ++i) c.push_back(static_cast<uint32_t>(samples.section(i).size()));
  return c;
}

WrittenShard writeShardFile(const std::string& path, const ShardContents& c) {
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "shard files are written in host order: little-endian");
  uint64_t cubes = c.cube_end - c.cube_begin;
  uint64_t id_count = c.offsets[cubes];
  ShardHeader h{};
  std::memcpy(h.magic, kShardMagic, sizeof h.magic);
  h.format_version = kFormatVersion;
  h.endian_tag = kEndianTag;
  h.fingerprint = c.fingerprint;
  h.shard_index = c.shard_index;
  h.shard_count = c.shard_count;
  h.grid_origin[0] = c.grid.origin.x;
  h.grid_origin[1] = c.grid.origin.y;
  h.grid_origin[2] = c.grid.origin.z;
  h.grid_dims[0] = static_cast<uint32_t>(c.grid.nx);
  h.grid_dims[1] = static_cast<uint32_t>(c.grid.ny);
  h.grid_dims[2] = static_cast<uint32_t>(c.grid.nz);
  h.cube_begin = c.cube_begin;
  h.cube_end = c.cube_end;
  h.id_count = id_count;
  h.offsets_offset = kShardHeaderSize;
  h.ids_offset = alignUp(h.offsets_offset + (cubes + 1) * sizeof(uint32_t));
  h.file_size = h.ids_offset + id_count * sizeof(uint32_t);
  putSections(h, c.section_samples);

  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0444);
  if (fd < 0) sysFail(path, "create");
  Hasher hash;
  try {
    static const char zeros[kSectionAlignment] = {};
    writeAll(fd, path, &h, sizeof h, hash);
    writeAll(fd, path, c.offsets, (cubes + 1) * sizeof(uint32_t), hash);
    writeAll(fd, path, zeros, h.ids_offset - (h.offsets_offset + (cubes + 1) * sizeof(uint32_t)), hash);
    writeAll(fd, path, c.ids, id_count * sizeof(uint32_t), hash);
    if (::fsync(fd) != 0) sysFail(path, "fsync");
  } catch (...) {
    ::close(fd);
    throw;
  }
  if (::close(fd) != 0) sysFail(path, "close");
  return {h.file_size, hash.finish()};
}

MappedShard::MappedShard(const std::string& file, const ShardExpectation& e, const std::string& name) : path_(name) {
  const std::string& path = name;
  int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) sysFail(path, "cannot open shard");
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    sysFail(path, "stat");
  }
  size_ = static_cast<uint64_t>(st.st_size);
  if (size_ < kShardHeaderSize) {
    ::close(fd);
    throw std::runtime_error(path + ": truncated: " + std::to_string(size_) + " bytes, smaller than the " +
                             std::to_string(kShardHeaderSize) + "-byte header");
  }
  data_ = ::mmap(nullptr, size_, PROT_READ, MAP_SHARED, fd, 0);
  if (data_ == MAP_FAILED) {
    data_ = nullptr;
    ::close(fd);
    sysFail(path, "mmap");
  }
  fd_ = fd;
  try {
    ShardHeader h;
    std::memcpy(&h, data_, sizeof h);
    auto refuse = [&](const std::string& what) { throw std::runtime_error(path + ": " + what); };
    if (std::memcmp(h.magic, kShardMagic, sizeof h.magic) != 0) refuse("not a roadmap shard (bad magic)");
    if (h.endian_tag != kEndianTag) refuse("written with another byte order");
    if (h.format_version != kFormatVersion)
      refuse("format version " + std::to_string(h.format_version) + ", this program reads " +
             std::to_string(kFormatVersion));
    if (h.fingerprint != e.fingerprint)
      refuse("fingerprint " + fingerprintHex(h.fingerprint) + " differs from the catalog's " +
             fingerprintHex(e.fingerprint) + " (built for another robot, discretization or cube size)");
    if (h.shard_index != e.shard_index || h.shard_count != e.shard_count)
      refuse("is shard " + std::to_string(h.shard_index) + " of " + std::to_string(h.shard_count) +
             ", expected shard " + std::to_string(e.shard_index) + " of " + std::to_string(e.shard_count));
    ShardHeader expected_sections{};
    putSections(expected_sections, e.section_samples);
    if (h.samples_per_section != expected_sections.samples_per_section ||
        h.section_count != expected_sections.section_count ||
        std::memcmp(h.section_samples, expected_sections.section_samples, sizeof h.section_samples) != 0) {
      SectionSampleCounts found;
      found.push_back(h.samples_per_section);
      const uint32_t n = h.section_count == 0 ? 3 : std::min<uint32_t>(h.section_count, kMaxSections);
      for (uint32_t i = 1; i < n; ++i)
        found.push_back(h.section_count == 0 ? h.samples_per_section : h.section_samples[i - 1]);
      refuse(describeSections(found) + ", expected " + describeSections(e.section_samples));
    }
    const int32_t eo[3] = {e.grid.origin.x, e.grid.origin.y, e.grid.origin.z};
    const uint32_t ed[3] = {uint32_t(e.grid.nx), uint32_t(e.grid.ny), uint32_t(e.grid.nz)};
    if (std::memcmp(h.grid_origin, eo, sizeof eo) != 0 || std::memcmp(h.grid_dims, ed, sizeof ed) != 0)
      refuse("cube grid " + describeGrid(h.grid_origin, h.grid_dims) + ", expected " + describeGrid(eo, ed));
    if (h.cube_begin != e.cube_begin || h.cube_end != e.cube_end || h.id_count != e.id_count)
      refuse("holds cubes [" + std::to_string(h.cube_begin) + ", " + std::to_string(h.cube_end) + ") with " +
             std::to_string(h.id_count) + " ids, expected [" + std::to_string(e.cube_begin) + ", " +
             std::to_string(e.cube_end) + ") with " + std::to_string(e.id_count));
    uint64_t cubes = h.cube_end - h.cube_begin;
    uint64_t ids_offset = alignUp(kShardHeaderSize + (cubes + 1) * sizeof(uint32_t));
    uint64_t expected_size = ids_offset + h.id_count * sizeof(uint32_t);
    if (h.offsets_offset != kShardHeaderSize || h.ids_offset != ids_offset || h.file_size != expected_size)
      refuse("header sizes are inconsistent");
    if (size_ != expected_size || size_ != e.bytes)
      refuse("size " + std::to_string(size_) + " bytes, expected " + std::to_string(e.bytes) +
             (size_ < expected_size ? " (truncated)" : ""));
    offsets_ = reinterpret_cast<const uint32_t*>(static_cast<const char*>(data_) + h.offsets_offset);
    ids_ = reinterpret_cast<const uint32_t*>(static_cast<const char*>(data_) + h.ids_offset);
    if (offsets_[0] != 0 || offsets_[cubes] != h.id_count) refuse("offsets table does not match the id count");
    // A corrupt table must not turn into reads outside the mapping.
    for (uint64_t i = 0; i < cubes; ++i)
      if (offsets_[i] > offsets_[i + 1])
        refuse("offsets table is not monotonic at cube " + std::to_string(h.cube_begin + i));
    begin_ = h.cube_begin;
    id_count_ = e.id_count;
    end_ = h.cube_end;
  } catch (...) {
    ::munmap(data_, size_);
    ::close(fd_);
    throw;
  }
}

MappedShard::~MappedShard() {
  if (data_) ::munmap(data_, size_);
  if (fd_ >= 0) ::close(fd_);
}

// A page of a mapping beyond the end of its file raises SIGBUS when read: the size is checked before
// every read of the mapping (one fstat, well under a microsecond; a query reads a few hundred cubes).
void MappedShard::checkSize() const {
  struct stat st {};
  if (::fstat(fd_, &st) != 0) throw StoreDamaged(path_ + ": cannot stat the mapped file: " + std::strerror(errno));
  if (static_cast<uint64_t>(st.st_size) < size_)
    throw StoreDamaged(path_ + ": truncated to " + std::to_string(st.st_size) + " bytes after it was loaded (" +
                       std::to_string(size_) + " mapped)");
}

IdSpan MappedShard::ids(uint64_t cube) const {
  checkSize();
  const volatile uint32_t* offsets = offsets_;  // one read each: the bytes may change under us
  const uint64_t first = offsets[cube - begin_], last = offsets[cube - begin_ + 1];
  if (first > last || last > id_count_)
    throw StoreDamaged(path_ + ": offsets of cube " + std::to_string(cube) + " are [" + std::to_string(first) + ", " +
                       std::to_string(last) + "), beyond the " + std::to_string(id_count_) +
                       " ids of the file (changed after it was loaded?)");
  return {ids_ + first, ids_ + last};
}

}  // namespace roadmap
