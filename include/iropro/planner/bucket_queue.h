#pragma once
// An open list for small non-negative integer keys: FIFO buckets by key. Deques, not vectors: an
// open list can hold hundreds of millions of entries, and a vector doubling at that size needs
// twice the memory for a moment.
#include <cstddef>
#include <deque>
#include <vector>

namespace iropro {
namespace planner {

template <typename Entry>
class BucketQueue {
 public:
  void push(int key, const Entry& e) {
    const size_t k = size_t(key);
    if (k >= buckets_.size()) buckets_.resize(k + 1);
    buckets_[k].push_back(e);
    if (size_ == 0 || k < min_) min_ = k;
    ++size_;
  }
  bool empty() const { return size_ == 0; }
  size_t size() const { return size_; }
  /// The oldest entry of the lowest key (the queue must not be empty).
  Entry pop() {
    while (buckets_[min_].empty()) ++min_;
    Entry e = buckets_[min_].front();
    buckets_[min_].pop_front();
    --size_;
    return e;
  }
  void clear() {
    buckets_.clear();
    min_ = size_ = 0;
  }

 private:
  std::vector<std::deque<Entry>> buckets_;
  size_t min_ = 0;
  size_t size_ = 0;
};

}  // namespace planner
}  // namespace iropro
