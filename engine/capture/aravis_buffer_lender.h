#pragma once
// Frames with no copy from Aravis (issue 24, docs/pipeline.md "Sources"): a
// cv::Mat whose pixels are an ArvBuffer's own, the buffer pushed back to its
// stream when the last Mat sharing those pixels is released, on whichever
// thread that is. A Mat may outlive the source that made it: every loan
// holds a reference to the stream (and the stream one to its device), so
// the stream is finalised when the last loan is returned.
//
// A camera needs free buffers to keep streaming, and a pipeline may hold a
// frame for a while (queues, the synchroniser's window), so at most
// `max_loans` buffers are lent at once; past that Lend() declines and the
// caller copies the pixels, which returns the buffer at once.
#include <cstddef>
#include <memory>

#include <opencv2/core.hpp>

typedef struct _ArvStream ArvStream;
typedef struct _ArvBuffer ArvBuffer;

namespace skywatch::aravis {

struct LenderShared;

class BufferLender {
 public:
  BufferLender(ArvStream* stream, int max_loans);
  ~BufferLender();
  BufferLender(const BufferLender&) = delete;
  BufferLender& operator=(const BufferLender&) = delete;

  // A Mat of rows x cols elements of `type`, rows `step` bytes apart, over
  // `data` (the buffer's image data) that now owns `buffer`; or an empty Mat,
  // `buffer` still the caller's, when max_loans buffers are out.
  cv::Mat Lend(ArvBuffer* buffer, void* data, int rows, int cols, int type, std::size_t step);
  // Buffers lent and not yet returned (thread-safe).
  int loans() const;

 private:
  std::shared_ptr<LenderShared> shared_;
  int max_loans_;
};

}  // namespace skywatch::aravis
