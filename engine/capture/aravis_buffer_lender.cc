#include "engine/capture/aravis_buffer_lender.h"

#include <arv.h>

#include <atomic>
#include <stdexcept>

namespace skywatch::aravis {

struct LenderShared {
  ArvStream* stream;
  std::atomic<int> loans{0};
  explicit LenderShared(ArvStream* s) : stream(static_cast<ArvStream*>(g_object_ref(s))) {}
  ~LenderShared() { g_object_unref(stream); }
  LenderShared(const LenderShared&) = delete;
  LenderShared& operator=(const LenderShared&) = delete;
};

namespace {

struct Loan {
  std::shared_ptr<LenderShared> shared;
  ArvBuffer* buffer;
};

// The allocator of lent Mats' pixels: allocating (a lent Mat re-created at
// another size) is the standard allocator's; releasing the lent pixels
// returns the buffer to its stream.
class LoanAllocator final : public cv::MatAllocator {
 public:
  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data, size_t* step,
                         cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    return cv::Mat::getStdAllocator()->allocate(dims, sizes, type, data, step, flags, usage);
  }
  bool allocate(cv::UMatData* u, cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    return cv::Mat::getStdAllocator()->allocate(u, flags, usage);
  }
  void deallocate(cv::UMatData* u) const override {
    if (u == nullptr) return;
    auto* loan = static_cast<Loan*>(u->userdata);
    arv_stream_push_buffer(loan->shared->stream, loan->buffer);
    loan->shared->loans.fetch_sub(1);
    delete loan;  // may finalise the stream (its last reference)
    delete u;
  }
};

LoanAllocator& Allocator() {
  // Never destroyed: a lent Mat may be released during exit.
  static LoanAllocator* const allocator = new LoanAllocator;
  return *allocator;
}

}  // namespace

BufferLender::BufferLender(ArvStream* stream, int max_loans)
    : shared_(std::make_shared<LenderShared>(stream)), max_loans_(max_loans) {
  if (max_loans < 0) throw std::invalid_argument("BufferLender: max_loans < 0");
}

BufferLender::~BufferLender() = default;

int BufferLender::loans() const { return shared_->loans.load(); }

cv::Mat BufferLender::Lend(ArvBuffer* buffer, void* data, int rows, int cols, int type,
                           std::size_t step) {
  // One caller (the source's Grab) lends; returns only lower the count.
  if (shared_->loans.load() >= max_loans_) return {};
  cv::Mat m(rows, cols, type, data, step);  // over the pixels, owning nothing yet
  auto* u = new cv::UMatData(&Allocator());
  u->data = u->origdata = static_cast<uchar*>(data);
  u->size = step * static_cast<std::size_t>(rows);
  u->refcount = 1;  // m's
  u->userdata = new Loan{shared_, buffer};
  m.u = u;
  m.allocator = &Allocator();
  shared_->loans.fetch_add(1);
  return m;
}

}  // namespace skywatch::aravis
