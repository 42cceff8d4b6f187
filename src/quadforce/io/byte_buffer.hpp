// A contiguous, growable byte buffer that does not initialise what it reserves: writers claim
// room for a whole record, write through a plain pointer, and commit what they wrote. Memory
// that is reserved but never written is never touched (so costs no page faults).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <memory>
#include <string_view>
#include <utility>

namespace quadforce::io {

class ByteBuffer {
 public:
  ByteBuffer() = default;
  ByteBuffer(const ByteBuffer&) = delete;
  ByteBuffer& operator=(const ByteBuffer&) = delete;
  ByteBuffer(ByteBuffer&& other) noexcept
      : data_(std::move(other.data_)),
        size_(std::exchange(other.size_, 0)),
        capacity_(std::exchange(other.capacity_, 0)) {}
  ByteBuffer& operator=(ByteBuffer&& other) noexcept {
    data_ = std::move(other.data_);
    size_ = std::exchange(other.size_, 0);
    capacity_ = std::exchange(other.capacity_, 0);
    return *this;
  }
  ~ByteBuffer() = default;

  /// Makes the capacity at least `bytes` (one allocation, nothing written).
  void reserve(std::size_t bytes) {
    if (bytes > capacity_) reallocate(bytes);
  }

  /// Room for at least `bytes` more bytes: a pointer to the end of the content. Write up to
  /// `bytes` bytes there, then commit().
  char* claim(std::size_t bytes) {
    if (capacity_ - size_ < bytes) reallocate(std::max(2 * capacity_, size_ + bytes));
    return data_.get() + size_;
  }

  /// Ends a write started by claim(): the content now ends at `end`.
  void commit(const char* end) { size_ = static_cast<std::size_t>(end - data_.get()); }

  void append(std::string_view bytes) {
    char* p = claim(bytes.size());
    if (!bytes.empty()) std::memcpy(p, bytes.data(), bytes.size());
    size_ += bytes.size();
  }

  std::string_view view() const { return {data_.get(), size_}; }
  /// The content, to rewrite bytes already committed in place.
  char* data() { return data_.get(); }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }

 private:
  void reallocate(std::size_t capacity) {
    std::unique_ptr<char[]> bigger(new char[capacity]);  // default-initialised: not zeroed
    if (size_ != 0) std::memcpy(bigger.get(), data_.get(), size_);
    data_ = std::move(bigger);
    capacity_ = capacity;
  }

  std::unique_ptr<char[]> data_;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;
};

}  // namespace quadforce::io
