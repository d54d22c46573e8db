/* The MCAP writer behind lib/cxx/mcap_writer.h: the vendored MCAP C++
 * library (third_party/mcap, MIT) compiled here once, its zstd and lz4
 * chunk compression from Debian's libzstd and liblz4. */
#define MCAP_IMPLEMENTATION
#include "cxx/mcap_writer.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <mcap/writer.hpp>
#include <mutex>
#include <new>
#include <string>
#include <thread>
#include <vector>

/* Messages are copied into `pending` on the caller's thread (the world's
 * loop) and written, chunks compressed and the file flushed, on a thread of
 * the writer's own: the loop never waits for compression or the disk. The
 * queue holds at most MAX_PENDING bytes; beyond that messages are dropped
 * (and counted) rather than the loop stalled. Schemas, channels,
 * attachments and metadata are written on the caller's thread, under
 * `wlock` (at start, before messages flow). */
namespace {
constexpr size_t MAX_PENDING = size_t(64) << 20;
constexpr size_t WAKE_BYTES = size_t(256) << 10;
constexpr int WAKE_MS = 20;
constexpr uint16_t CLOSE_CHUNK = 0xffff;  // a queue entry that closes the open chunk
struct Entry {
  uint16_t channel;
  uint32_t sequence;
  uint64_t log_time, publish_time, len;
};
}  // namespace

struct morsim__mcap {
  mcap::McapWriter writer;
  std::mutex wlock;  // the writer and `error`
  std::string error;
  std::string error_copy;  // what morsim__mcap_error last returned
  uint64_t chunks = 0;
  std::mutex qlock;  // the queue
  std::condition_variable wake;
  std::vector<char> pending;
  bool stop = false;
  bool urgent = false;  // a chunk to close is queued
  std::atomic<uint64_t> messages{0};
  std::atomic<uint64_t> dropped{0};
  std::atomic<bool> failed{false};  // the writer's thread hit an error (in `error`)
  std::thread thread;
};

namespace {

void set_error(char *err, size_t err_len, const std::string &msg) {
  if (!err || !err_len) return;
  size_t n = msg.size() < err_len - 1 ? msg.size() : err_len - 1;
  std::memcpy(err, msg.data(), n);
  err[n] = '\0';
}

mcap::KeyValueMap pairs(const char *const *kv) {
  mcap::KeyValueMap map;
  for (size_t i = 0; kv && kv[i] && kv[i + 1]; i += 2) map[kv[i]] = kv[i + 1];
  return map;
}

/* A chunk written since the last look: hand it to the kernel now. */
void flush_new_chunks(morsim__mcap *m) {
  uint64_t chunks = m->writer.statistics().chunkCount;
  if (chunks != m->chunks) {
    m->chunks = chunks;
    if (auto *sink = m->writer.dataSink()) sink->flush();
  }
}

/* The writer's thread: takes the queue as a whole, writes it. */
void writer_main(morsim__mcap *m) {
  std::vector<char> batch;
  for (;;) {
    bool stop;
    {
      std::unique_lock<std::mutex> q(m->qlock);
      /* Woken for a full batch, a chunk to close or the end; otherwise it
       * looks every WAKE_MS (waking it per message would cost the loop a
       * futex call each). */
      m->wake.wait_for(q, std::chrono::milliseconds(WAKE_MS),
                       [m] { return m->stop || m->urgent || m->pending.size() >= WAKE_BYTES; });
      batch.swap(m->pending);
      m->urgent = false;
      stop = m->stop;
    }
    std::lock_guard<std::mutex> w(m->wlock);
    for (size_t at = 0; at + sizeof(Entry) <= batch.size();) {
      Entry e;
      std::memcpy(&e, batch.data() + at, sizeof e);
      at += sizeof e;
      try {
        if (e.channel == CLOSE_CHUNK) {
          m->writer.closeLastChunk();
          m->chunks = m->writer.statistics().chunkCount;
          if (auto *sink = m->writer.dataSink()) sink->flush();
        } else {
          mcap::Message msg;
          msg.channelId = e.channel;
          msg.sequence = e.sequence;
          msg.logTime = e.log_time;
          msg.publishTime = e.publish_time;
          msg.dataSize = e.len;
          msg.data = reinterpret_cast<const std::byte *>(batch.data() + at);
          mcap::Status st = m->writer.write(msg);
          if (!st.ok() && m->error.empty()) {
            m->error = st.message;
            m->failed = true;
          }
          flush_new_chunks(m);
        }
      } catch (const std::exception &ex) {
        if (m->error.empty()) m->error = ex.what();
        m->failed = true;
      }
      at += e.len;
    }
    batch.clear();
    if (batch.capacity() > MAX_PENDING) batch.shrink_to_fit();
    if (stop) return;
  }
}

/* Queues an entry; false when the queue is full (the message is dropped). */
bool enqueue(morsim__mcap *m, const Entry &e, const void *data) {
  bool kick;
  {
    std::lock_guard<std::mutex> q(m->qlock);
    size_t at = m->pending.size();
    if (at + sizeof e + e.len > MAX_PENDING) return false;
    m->pending.resize(at + sizeof e + e.len);
    std::memcpy(m->pending.data() + at, &e, sizeof e);
    if (e.len) std::memcpy(m->pending.data() + at + sizeof e, data, e.len);
    /* Once per batch: when it becomes full, or for a chunk to close now. */
    kick = e.channel == CLOSE_CHUNK || (at < WAKE_BYTES && at + sizeof e + e.len >= WAKE_BYTES);
    if (e.channel == CLOSE_CHUNK) m->urgent = true;
  }
  if (kick) m->wake.notify_one();
  return true;
}

}  // namespace

extern "C" {

morsim__mcap *morsim__mcap_open(const char *path, const char *compression, uint64_t chunk_size,
                                char *err, size_t err_len) {
  try {
    mcap::McapWriterOptions opts("");
    std::string c = compression ? compression : "";
    if (c == "zstd") {
      opts.compression = mcap::Compression::Zstd;
    } else if (c == "lz4") {
      opts.compression = mcap::Compression::Lz4;
    } else if (c.empty() || c == "none") {
      opts.compression = mcap::Compression::None;
    } else {
      set_error(err, err_len, "unknown compression '" + c + "' (zstd, lz4 or none)");
      return nullptr;
    }
    opts.compressionLevel = mcap::CompressionLevel::Fast;
    if (chunk_size) opts.chunkSize = chunk_size;
    auto *m = new morsim__mcap();
    mcap::Status st = m->writer.open(path, opts);
    if (!st.ok()) {
      set_error(err, err_len, st.message);
      delete m;
      return nullptr;
    }
    m->thread = std::thread(writer_main, m);
    return m;
  } catch (const std::exception &e) {
    set_error(err, err_len, e.what());
    return nullptr;
  }
}

uint16_t morsim__mcap_schema(morsim__mcap *m, const char *name, const char *encoding,
                             const char *data, size_t len) {
  try {
    std::lock_guard<std::mutex> w(m->wlock);
    mcap::Schema s(name, encoding,
                   mcap::ByteArray(reinterpret_cast<const std::byte *>(data),
                                   reinterpret_cast<const std::byte *>(data) + len));
    m->writer.addSchema(s);
    return s.id;
  } catch (const std::exception &e) {
    m->error = e.what();
    return 0;
  }
}

uint16_t morsim__mcap_channel(morsim__mcap *m, const char *topic, const char *encoding,
                              uint16_t schema, const char *const *meta) {
  try {
    std::lock_guard<std::mutex> w(m->wlock);
    mcap::Channel ch(topic, encoding, schema, pairs(meta));
    m->writer.addChannel(ch);
    return ch.id;
  } catch (const std::exception &e) {
    m->error = e.what();
    return MORSIM__MCAP_NO_CHANNEL;
  }
}

int morsim__mcap_write(morsim__mcap *m, uint16_t channel, uint32_t sequence, uint64_t log_time,
                       uint64_t publish_time, const void *data, size_t len) {
  try {
    Entry e{channel, sequence, log_time, publish_time, len};
    if (!enqueue(m, e, data)) {
      m->dropped++;
      return -1;
    }
    m->messages++;
    return m->failed ? -1 : 0; /* queued, but the file has a problem */
  } catch (const std::exception &) {  // out of memory
    m->dropped++;
    return -1;
  }
}

int morsim__mcap_attach(morsim__mcap *m, const char *name, const char *media_type,
                        const void *data, size_t len, uint64_t log_time) {
  try {
    std::lock_guard<std::mutex> w(m->wlock);
    mcap::Attachment a;
    a.logTime = a.createTime = log_time;
    a.name = name;
    a.mediaType = media_type;
    a.dataSize = len;
    a.data = static_cast<const std::byte *>(data);
    mcap::Status st = m->writer.write(a);
    if (!st.ok()) {
      m->error = st.message;
      return -1;
    }
    return 0;
  } catch (const std::exception &e) {
    m->error = e.what();
    return -1;
  }
}

int morsim__mcap_metadata(morsim__mcap *m, const char *name, const char *const *kv) {
  try {
    std::lock_guard<std::mutex> w(m->wlock);
    mcap::Metadata md;
    md.name = name;
    md.metadata = pairs(kv);
    mcap::Status st = m->writer.write(md);
    if (!st.ok()) {
      m->error = st.message;
      return -1;
    }
    return 0;
  } catch (const std::exception &e) {
    m->error = e.what();
    return -1;
  }
}

void morsim__mcap_close_chunk(morsim__mcap *m) {
  try {
    Entry e{CLOSE_CHUNK, 0, 0, 0, 0};
    static const char nothing = 0; /* no data; never NULL (gcc -O3 -Wnonnull) */
    enqueue(m, e, &nothing);
  } catch (const std::exception &) {
  }
}

uint64_t morsim__mcap_messages(const morsim__mcap *m) { return m->messages; }

uint64_t morsim__mcap_dropped(const morsim__mcap *m) { return m->dropped; }

const char *morsim__mcap_error(morsim__mcap *m) {
  std::lock_guard<std::mutex> w(m->wlock);
  if (m->error.empty() && m->dropped) m->error_copy = "the writer fell behind: messages dropped";
  else m->error_copy = m->error;
  return m->error_copy.c_str();
}

int morsim__mcap_close(morsim__mcap *m) {
  if (!m) return 0;
  int rc = 0;
  {
    std::lock_guard<std::mutex> q(m->qlock);
    m->stop = true;
  }
  m->wake.notify_one();
  if (m->thread.joinable()) m->thread.join();
  try {
    m->writer.close();
  } catch (const std::exception &) {
    rc = -1;
  }
  delete m;
  return rc;
}

const char *morsim__mcap_library_version(void) { return MCAP_LIBRARY_VERSION; }

}  // extern "C"
