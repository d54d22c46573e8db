/* What the unit tests of the cluster layer share (static inline only). */
#ifndef MORSIM_TESTS_CLUSTER_SUPPORT_H
#define MORSIM_TESTS_CLUSTER_SUPPORT_H

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

/* Cyclone DDS on a private domain (1..232 from the pid plus `offset`, so
 * that two test binaries running at once differ), loopback only, no
 * multicast. Called before the first world starts DDS. */
static inline void us_cluster_private_domain(int offset) {
  char uri[1024];
  snprintf(uri, sizeof uri,
           "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>"
           "<NetworkInterface name=\"lo\"/></Interfaces><AllowMulticast>false</AllowMulticast>"
           "</General><Discovery><ExternalDomainId>%d</ExternalDomainId>"
           "<ParticipantIndex>auto</ParticipantIndex>"
           "<MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>"
           "<Peers><Peer address=\"127.0.0.1\"/></Peers><SPDPInterval>200ms</SPDPInterval>"
           "</Discovery></Domain></CycloneDDS>",
           1 + (int)((getpid() + offset) % 232));
  setenv("CYCLONEDDS_URI", uri, 1);
}

#endif
