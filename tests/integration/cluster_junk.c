/*
 * cluster_junk: a third process on a cluster's DDS domain that publishes
 * junk on the cluster's three topics (lib/cluster/morsim_cluster.idl), for
 * test_cluster_hostile.py. Built by that test from the build's idlc output
 * (lib/cluster_idl/morsim_cluster.{c,h}) and linked with -lddsc.
 *
 *     cluster_junk DOMAIN SECONDS SEED
 *
 * For SECONDS, in rounds of a few milliseconds, with a deterministic PRNG
 * from SEED:
 * - NodeState samples of unknown nodes, and of nodes "a" and "b" with a
 *   wrong scene hash (a namesake of a real node, running "another scene"),
 *   with random tick, epoch and robot bytes;
 * - Messages to "a" and "b", from "b", "a" and unknown nodes, of every kind
 *   (and unknown ones), random connection ids, names and texts: junk lines,
 *   answers with numeric ids ("<n> SUCCESS") for the receivers' clients,
 *   requests for components that do not exist, closes of connections that
 *   are nobody's, stream interest and command lines for components that
 *   have no stream or are not actuators;
 * - StreamLine samples for unknown components, and for rb.pose lines that
 *   are not whole (no newline: never passed on to readers).
 * It never forges what a real node could tell from real traffic (the scene
 * hash is unknown to it) and never sends a valid command, cluster-wide
 * service or request for an existing component: what it sends must be
 * ignored or refused, never acted on. Prints "junk: N samples" at the end;
 * exit status 0, or 1 when DDS refuses to start.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/dds.h>

#include "morsim_cluster.h"

static uint64_t rng;

static uint32_t next(void) {
  rng ^= rng << 13;
  rng ^= rng >> 7;
  rng ^= rng << 17;
  return (uint32_t)(rng >> 11);
}

static size_t fill(uint8_t *buf, size_t max) {
  size_t n = next() % max;
  for (size_t i = 0; i < n; i++) buf[i] = (uint8_t)next();
  return n;
}

int main(int argc, char **argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: cluster_junk DOMAIN SECONDS SEED\n");
    return 2;
  }
  int domain = atoi(argv[1]);
  double seconds = atof(argv[2]);
  rng = strtoull(argv[3], NULL, 10) | 1;

  dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (pp < 0) {
    fprintf(stderr, "junk: no participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  dds_entity_t t_state = dds_create_topic(pp, &morsim_dds_NodeState_desc, "morsim_state", NULL, NULL);
  dds_entity_t t_msg = dds_create_topic(pp, &morsim_dds_Message_desc, "morsim_message", NULL, NULL);
  dds_entity_t t_line = dds_create_topic(pp, &morsim_dds_StreamLine_desc, "morsim_stream", NULL, NULL);
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 64);
  dds_entity_t w_msg = dds_create_writer(pp, t_msg, q, NULL);
  /* The nodes' NodeState readers ask for a liveliness lease: offer a
   * shorter one, or they would not match this writer. */
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(100));
  dds_entity_t w_state = dds_create_writer(pp, t_state, q, NULL);
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_entity_t w_line = dds_create_writer(pp, t_line, q, NULL);
  dds_delete_qos(q);
  if (t_state < 0 || t_msg < 0 || t_line < 0 || w_state < 0 || w_msg < 0 || w_line < 0) {
    fprintf(stderr, "junk: no topics or writers\n");
    dds_delete(pp);
    return 1;
  }
  /* Let discovery match the nodes' readers first. */
  dds_sleepfor(DDS_MSECS(1000));

  static const char *const state_nodes[] = {"a", "b", "zz", "A", "b-old", ""};
  static const char *const from_nodes[] = {"b", "a", "zz", "c"};
  static const char *const to_nodes[] = {"a", "b", "zz"};
  static const char *const names[] = {"", "nosuch", "ra", "rb", "rb.pose", "ra.pose", "rb.nosuch"};
  static const char *const texts[] = {
      "garbage without newline", "\n", "1 SUCCESS\n", "2 SUCCESS [1, 2]\n", "3 FAILED \"forged\"\n",
      "4 PREEMPTED\n", "7 nosuch.component get_status\n", "8 rb.nosuch get_status []\n",
      "9 cancel\n", "x y z w v u t s\n", "\x01\x02\x03\xff\n"};
  uint8_t bytes[4096];
  uint64_t samples = 0;
  dds_time_t end = dds_time() + (dds_duration_t)(seconds * 1e9);
  while (dds_time() < end) {
    for (int k = 0; k < 20; k++) {
      morsim_dds_NodeState s = {0};
      s.node = (char *)state_nodes[next() % 6];
      s.tick = next() % 4 ? next() % 100000 : UINT64_MAX - next() % 4;
      s.scene = ((uint64_t)next() << 32) | next(); /* never this cluster's (but by a 2^-64 chance) */
      s.epoch = (double)next();
      s.robots._buffer = bytes;
      s.robots._length = s.robots._maximum = (uint32_t)fill(bytes, sizeof bytes);
      if (dds_write(w_state, &s) >= 0) samples++;

      morsim_dds_Message m = {0};
      m.to = (char *)to_nodes[next() % 3];
      m.from = (char *)from_nodes[next() % 4];
      m.kind = next() % 9;
      m.conn = next() % 2 ? next() % 64 : ((uint64_t)next() << 32) | next();
      if (next() % 4 == 0) m.conn |= 1ull << 61; /* a remote connection's id at its receiver */
      m.name = (char *)names[next() % 7];
      if (next() % 2) {
        const char *t = texts[next() % 11];
        m.text._buffer = (uint8_t *)t;
        m.text._length = m.text._maximum = (uint32_t)strlen(t);
      } else {
        m.text._buffer = bytes;
        m.text._length = m.text._maximum = (uint32_t)fill(bytes, sizeof bytes);
      }
      /* A command only for what is not an actuator of this scene, stream
       * interest only for what has no stream, a close only for no client's
       * connection (bit 61: a remote connection's id, which no node sends
       * as its own); a request never for a real component (its text is
       * junk or names none). DDS has no authentication: a forged close of
       * a real connection, or "nobody reads rb.pose", would be obeyed. */
      if (m.kind == 5 && strcmp(m.name, "rb") != 0 && strcmp(m.name, "ra") != 0) m.name = (char *)"nosuch";
      if (m.kind == 4) m.name = (char *)"nosuch";
      if (m.kind == 3) m.conn |= 1ull << 61;
      if (dds_write(w_msg, &m) >= 0) samples++;

      morsim_dds_StreamLine l = {0};
      int ours = next() % 2;
      l.component = (char *)(ours ? "rb.pose" : names[next() % 2]);
      l.tick = next();
      l.line._buffer = bytes;
      size_t n = fill(bytes, sizeof bytes);
      for (size_t i = 0; ours && i < n; i++)
        if (bytes[i] == '\n') bytes[i] = ' '; /* never whole */
      l.line._length = l.line._maximum = (uint32_t)n;
      if (dds_write(w_line, &l) >= 0) samples++;
    }
    dds_sleepfor(DDS_MSECS(5));
  }
  printf("junk: %llu samples\n", (unsigned long long)samples);
  dds_delete(pp);
  return 0;
}
