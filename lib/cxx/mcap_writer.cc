/* The MCAP writer behind lib/cxx/mcap_writer.h: the vendored MCAP C++
 * library (third_party/mcap, MIT) compiled here once, its zstd and lz4
 * chunk compression from Debian's libzstd and liblz4. */
#define MCAP_IMPLEMENTATION
#include "cxx/mcap_writer.h"

#include <cstring>
#include <exception>
#include <mcap/writer.hpp>
#include <new>
#include <string>

struct morsim__mcap {
  mcap::McapWriter writer;
  std::string error;
  uint64_t chunks = 0;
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
    return m;
  } catch (const std::exception &e) {
    set_error(err, err_len, e.what());
    return nullptr;
  }
}

uint16_t morsim__mcap_schema(morsim__mcap *m, const char *name, const char *encoding,
                             const char *data, size_t len) {
  try {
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
    mcap::Message msg;
    msg.channelId = channel;
    msg.sequence = sequence;
    msg.logTime = log_time;
    msg.publishTime = publish_time;
    msg.dataSize = len;
    msg.data = static_cast<const std::byte *>(data);
    mcap::Status st = m->writer.write(msg);
    if (!st.ok()) {
      m->error = st.message;
      return -1;
    }
    flush_new_chunks(m);
    return 0;
  } catch (const std::exception &e) {
    m->error = e.what();
    return -1;
  }
}

int morsim__mcap_attach(morsim__mcap *m, const char *name, const char *media_type,
                        const void *data, size_t len, uint64_t log_time) {
  try {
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
    m->writer.closeLastChunk();
    m->chunks = m->writer.statistics().chunkCount;
    if (auto *sink = m->writer.dataSink()) sink->flush();
  } catch (const std::exception &e) {
    m->error = e.what();
  }
}

uint64_t morsim__mcap_messages(const morsim__mcap *m) {
  return m->writer.statistics().messageCount;
}

const char *morsim__mcap_error(const morsim__mcap *m) { return m->error.c_str(); }

int morsim__mcap_close(morsim__mcap *m) {
  if (!m) return 0;
  int rc = 0;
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
