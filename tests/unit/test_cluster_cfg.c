/* Unit tests for the cluster configuration (lib/world/cluster.c,
 * lib/api/cluster_api.c, the scene's "cluster" block and robots' "node"):
 * who owns what, as doc/cluster.md "Ownership" states it. No DDS here:
 * ownership is computed by morsim__cluster_assign, which the world's build
 * calls, and which these tests call directly on unstarted worlds. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "unit_support.h"
#include "world/cluster.h"
#include "world/world.h"

static morsim_world *w;

static void setup(void) { w = us_world_new(1); }

static void teardown(void) {
  morsim_world_free(w);
  w = NULL;
}

static void robot_at(const char *name, double x) {
  ck_assert_int_eq(morsim_robot_add(w, "ATRV", name), 0);
  morsim_pose p = {x, 0, 0.1, 0, 0, 0};
  ck_assert_int_eq(morsim_object_set_pose(w, name, &p), 0);
}

/* The name of the node that owns object `name` (after assign). */
static const char *owner_of(const char *name) {
  morsim__object *o = morsim__world_find(w, name);
  ck_assert_ptr_nonnull(o);
  ck_assert_ptr_nonnull(w->cluster.owner);
  int i = w->cluster.owner[o->index];
  ck_assert_int_ge(i, 0);
  ck_assert_int_lt(i, w->cluster.nnodes);
  return w->cluster.nodes[i];
}

static void assign_ok(void) {
  int rc = morsim__cluster_assign(w);
  ck_assert_msg(rc == 0, "assign = %d: %s", rc, morsim_world_errmsg(w));
}

/* Fails with `code` and a message holding `needle`. */
static void fails_with(int rc, int code, const char *needle) {
  const char *m = morsim_world_errmsg(w);
  ck_assert_msg(rc == code, "rc = %d (%s), expected %s; message: %s", rc, morsim_err_name(rc),
                morsim_err_name(code), m);
  ck_assert_msg(strstr(m, needle) != NULL, "message '%s' lacks '%s'", m, needle);
}

START_TEST(defaults) {
  ck_assert_str_eq(w->cluster.node, "");
  ck_assert_int_eq(w->cluster.time_mode, MORSIM_CLUSTER_LOCKSTEP);
  ck_assert_int_eq(w->cluster.skew, MORSIM_CLUSTER_DEFAULT_SKEW);
  ck_assert(w->cluster.lease == MORSIM_CLUSTER_DEFAULT_LEASE);
  ck_assert_int_eq(w->cluster.domain, 0);
  ck_assert_ptr_null(w->cluster.interfaces);
}
END_TEST

/* FNV-1a 64 of the name, mod the number of rule nodes. The expected owners
 * were computed outside the library (Python: h = 0xcbf29ce484222325; per
 * byte h ^= b; h = h * 0x100000001b3 mod 2^64), e.g. FNV-1a("r0") =
 * 0x08dc8407b57be91f, mod 3 = 2. */
START_TEST(hash_rule) {
  static const char *const names[] = {"r0", "r1", "r2", "r3", "r4", "r5", "r6", "r7", "robot", "alpha"};
  static const char *const expected[] = {"c", "b", "b", "a", "b", "a", "a", "c", "a", "a"};
  for (int i = 0; i < 10; i++) robot_at(names[i], i);
  ck_assert_int_eq(morsim_world_set_cluster_rule(w, "a,b,c", "hash", 0), 0);
  ck_assert_int_eq(morsim_world_set_cluster_node(w, "b"), 0);
  assign_ok();
  ck_assert_int_eq(w->cluster.nnodes, 3);
  ck_assert_str_eq(w->cluster.nodes[0], "a");
  ck_assert_str_eq(w->cluster.nodes[2], "c");
  ck_assert_int_eq(w->cluster.self, 1);
  for (int i = 0; i < 10; i++) ck_assert_msg(strcmp(owner_of(names[i]), expected[i]) == 0,
                                             "%s: %s, expected %s", names[i], owner_of(names[i]),
                                             expected[i]);
  /* Remote is everything not owned by b. */
  ck_assert(!morsim__object_remote(w, morsim__world_find(w, "r1")));
  ck_assert(morsim__object_remote(w, morsim__world_find(w, "r0")));
}
END_TEST

/* floor(x / cell) floor-mod the nodes: stripes [0, 10) a, [10, 20) b,
 * [20, 30) a...; [-10, 0) is stripe -1, which is b, and -30.5 is in
 * stripe -4, which is a. */
START_TEST(grid_rule) {
  static const double xs[] = {0.0, 9.999, 10.0, 25.0, -0.001, -10.0, -10.001, -30.5, 99999.0};
  static const char *const expected[] = {"a", "a", "b", "a", "b", "b", "a", "a", "b"};
  char name[16];
  for (int i = 0; i < 9; i++) {
    snprintf(name, sizeof name, "g%d", i);
    robot_at(name, xs[i]);
  }
  ck_assert_int_eq(morsim_world_set_cluster_rule(w, "a,b", "grid", 10.0), 0);
  ck_assert_int_eq(morsim_world_set_cluster_node(w, "a"), 0);
  assign_ok();
  for (int i = 0; i < 9; i++) {
    snprintf(name, sizeof name, "g%d", i);
    ck_assert_msg(strcmp(owner_of(name), expected[i]) == 0, "x = %g: %s, expected %s", xs[i],
                  owner_of(name), expected[i]);
  }
}
END_TEST

/* Three nodes, negative stripes: stripe -1 -> 2, -2 -> 1, -3 -> 0, -4 -> 2. */
START_TEST(grid_negative_three) {
  robot_at("m1", -0.5);
  robot_at("m2", -1.5);
  robot_at("m3", -2.5);
  robot_at("m4", -3.5);
  robot_at("p3", 3.2);
  ck_assert_int_eq(morsim_world_set_cluster_rule(w, "x,y,z", "grid", 1.0), 0);
  ck_assert_int_eq(morsim_world_set_cluster_node(w, "x"), 0);
  assign_ok();
  ck_assert_str_eq(owner_of("m1"), "z");
  ck_assert_str_eq(owner_of("m2"), "y");
  ck_assert_str_eq(owner_of("m3"), "x");
  ck_assert_str_eq(owner_of("m4"), "z");
  ck_assert_str_eq(owner_of("p3"), "x");
}
END_TEST

/* An explicit node wins over the rule; the later of two wins; explicit
 * nodes not among the rule's come after them in order of first use, and
 * this node last when nobody names it. */
START_TEST(explicit_wins) {
  robot_at("r0", 0); /* hash: c */
  robot_at("r3", 0); /* hash: a */
  robot_at("r5", 0); /* hash: a */
  ck_assert_int_eq(morsim_world_set_cluster_rule(w, "a,b,c", "hash", 0), 0);
  ck_assert_int_eq(morsim_robot_set_node(w, "r0", "b"), 0);
  ck_assert_int_eq(morsim_robot_set_node(w, "r3", "extra"), 0);
  ck_assert_int_eq(morsim_robot_set_node(w, "r5", "zz"), 0);
  ck_assert_int_eq(morsim_robot_set_node(w, "r5", "a"), 0); /* later wins: zz is never used */
  ck_assert_int_eq(morsim_world_set_cluster_node(w, "watcher"), 0);
  assign_ok();
  ck_assert_str_eq(owner_of("r0"), "b");
  ck_assert_str_eq(owner_of("r3"), "extra");
  ck_assert_str_eq(owner_of("r5"), "a");
  ck_assert_int_eq(w->cluster.nnodes, 5);
  ck_assert_str_eq(w->cluster.nodes[3], "extra");
  ck_assert_str_eq(w->cluster.nodes[4], "watcher");
  ck_assert_int_eq(w->cluster.self, 4);
  for (int i = 0; i < w->nobjects; i++) ck_assert(morsim__object_remote(w, w->objects[i]));
}
END_TEST

/* Without a rule every robot needs an explicit node. */
START_TEST(explicit_only) {
  robot_at("one", 0);
  robot_at("two", 0);
  ck_assert_int_eq(morsim_robot_set_node(w, "one", "a"), 0);
  ck_assert_int_eq(morsim_robot_set_node(w, "two", "b"), 0);
  ck_assert_int_eq(morsim_world_set_cluster_node(w, "b"), 0);
  assign_ok();
  ck_assert_int_eq(w->cluster.nnodes, 2);
  ck_assert_str_eq(owner_of("one"), "a");
  ck_assert_str_eq(owner_of("two"), "b");
  ck_assert_int_eq(w->cluster.self, 1);
}
END_TEST

START_TEST(no_node_no_rule) {
  robot_at("one", 0);
  robot_at("lost", 0);
  ck_assert_int_eq(morsim_robot_set_node(w, "one", "a"), 0);
  ck_assert_int_eq(morsim_world_set_cluster_node(w, "a"), 0);
  fails_with(morsim__cluster_assign(w), MORSIM_EINVAL,
             "robot 'lost' has no node and the scene gives no cluster rule");
  ck_assert_ptr_null(w->cluster.owner);
  /* and the start fails the same way */
  fails_with(morsim_world_start(w), MORSIM_EINVAL, "robot 'lost' has no node");
}
END_TEST

/* Components follow their robot, whatever the rule would say of them. */
START_TEST(components_follow) {
  robot_at("r0", 0); /* hash: c */
  ck_assert_int_eq(morsim_component_add(w, "Pose", "r0.pose"), 0);
  ck_assert_int_eq(morsim_component_add(w, "MotionVW", "r0.motion"), 0);
  robot_at("r1", 0); /* hash: b */
  ck_assert_int_eq(morsim_component_add(w, "Pose", "r1.pose"), 0);
  ck_assert_int_eq(morsim_world_set_cluster_rule(w, "a,b,c", "hash", 0), 0);
  ck_assert_int_eq(morsim_world_set_cluster_node(w, "c"), 0);
  assign_ok();
  ck_assert_str_eq(owner_of("r0.pose"), "c");
  ck_assert_str_eq(owner_of("r0.motion"), "c");
  ck_assert_str_eq(owner_of("r1.pose"), "b");
  ck_assert(!morsim__object_remote(w, morsim__world_find(w, "r0.motion")));
  ck_assert(morsim__object_remote(w, morsim__world_find(w, "r1.pose")));
}
END_TEST

/* Not a node: assign does nothing, the owner table stays NULL, nothing is
 * remote, and a started world names no node for its robots. */
START_TEST(not_clustered) {
  robot_at("solo", 0);
  ck_assert_int_eq(morsim_world_set_cluster_rule(w, "a,b", "hash", 0), 0);
  ck_assert_int_eq(morsim_robot_set_node(w, "solo", "b"), 0);
  assign_ok();
  ck_assert_ptr_null(w->cluster.owner);
  ck_assert(!morsim__object_remote(w, morsim__world_find(w, "solo")));
  ck_assert_ptr_null(morsim_robot_node(w, "solo")); /* not started */
  ck_assert(strstr(morsim_world_errmsg(w), "before the world starts") != NULL);
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_ptr_null(w->cluster.owner);
  const char *node = morsim_robot_node(w, "solo");
  ck_assert_ptr_nonnull(node);
  ck_assert_str_eq(node, "");
  ck_assert_ptr_null(morsim_robot_node(w, "nobody"));
  ck_assert(strstr(morsim_world_errmsg(w), "no robot 'nobody'") != NULL);
  /* configuration is over */
  fails_with(morsim_world_set_cluster_node(w, "a"), MORSIM_ESTATE, "has started");
  fails_with(morsim_robot_set_node(w, "solo", "a"), MORSIM_ESTATE, "has started");
}
END_TEST

START_TEST(node_names) {
  ck_assert(morsim__node_name_valid("a"));
  ck_assert(morsim__node_name_valid("node_1-B"));
  ck_assert(morsim__node_name_valid("0123456789012345678901234567890")); /* 31 bytes */
  ck_assert(!morsim__node_name_valid("01234567890123456789012345678901")); /* 32 */
  ck_assert(!morsim__node_name_valid(""));
  ck_assert(!morsim__node_name_valid(NULL));
  ck_assert(!morsim__node_name_valid("a b"));
  ck_assert(!morsim__node_name_valid("a.b"));
  ck_assert(!morsim__node_name_valid("a,b"));
  ck_assert(!morsim__node_name_valid("n\xc3\xa9"));
  fails_with(morsim_world_set_cluster_node(w, "bad name"), MORSIM_EINVAL, "invalid node name 'bad name'");
  ck_assert_str_eq(w->cluster.node, "");
  ck_assert_int_eq(morsim_world_set_cluster_node(w, "ok"), 0);
  ck_assert_str_eq(w->cluster.node, "ok");
  ck_assert_int_eq(morsim_world_set_cluster_node(w, ""), 0); /* leaves the cluster */
  ck_assert_str_eq(w->cluster.node, "");
  ck_assert_int_eq(morsim_world_set_cluster_node(w, "ok"), 0);
  ck_assert_int_eq(morsim_world_set_cluster_node(w, NULL), 0);
  ck_assert_str_eq(w->cluster.node, "");
  robot_at("r", 0);
  fails_with(morsim_robot_set_node(w, "r", "x/y"), MORSIM_EINVAL, "invalid node name 'x/y'");
  fails_with(morsim_robot_set_node(w, "r", NULL), MORSIM_EINVAL, "invalid node name");
  fails_with(morsim_robot_set_node(w, "ghost", "a"), MORSIM_ENOENT, "no robot 'ghost'");
  ck_assert_int_eq(morsim_component_add(w, "Pose", "r.pose"), 0);
  fails_with(morsim_robot_set_node(w, "r.pose", "a"), MORSIM_ENOENT, "no robot 'r.pose'");
  ck_assert_int_eq(w->cluster.nassigns, 0);
}
END_TEST

START_TEST(rule_errors) {
  fails_with(morsim_world_set_cluster_rule(w, "a,b", "stripes", 1), MORSIM_EINVAL,
             "unknown cluster rule 'stripes'");
  fails_with(morsim_world_set_cluster_rule(w, "a,a", "hash", 0), MORSIM_EINVAL, "'a' is given twice");
  fails_with(morsim_world_set_cluster_rule(w, "a,,b", "hash", 0), MORSIM_EINVAL, "invalid node name ''");
  fails_with(morsim_world_set_cluster_rule(w, "a,b,", "hash", 0), MORSIM_EINVAL, "empty name");
  fails_with(morsim_world_set_cluster_rule(w, "a,b c", "hash", 0), MORSIM_EINVAL, "invalid node name 'b c'");
  fails_with(morsim_world_set_cluster_rule(w, "", "hash", 0), MORSIM_EINVAL, "needs nodes");
  fails_with(morsim_world_set_cluster_rule(w, NULL, "grid", 1), MORSIM_EINVAL, "needs nodes");
  fails_with(morsim_world_set_cluster_rule(w, "a", "grid", 0), MORSIM_ERANGE, "cell");
  fails_with(morsim_world_set_cluster_rule(w, "a", "grid", NAN), MORSIM_ERANGE, "cell");
  fails_with(morsim_world_set_cluster_rule(w, "a", "grid", -5), MORSIM_ERANGE, "cell");
  /* 65 nodes */
  char list[65 * 4] = "";
  for (int i = 0; i < 65; i++) snprintf(list + strlen(list), sizeof list - strlen(list), "%sn%d", i ? "," : "", i);
  fails_with(morsim_world_set_cluster_rule(w, list, "hash", 0), MORSIM_EINVAL, "more than 64");
  /* nothing changed by the failures */
  ck_assert_int_eq(w->cluster.nrule_nodes, 0);
  ck_assert_int_eq(w->cluster.rule, MORSIM__RULE_NONE);
  *strrchr(list, ',') = '\0'; /* 64 is fine */
  ck_assert_int_eq(morsim_world_set_cluster_rule(w, list, "hash", 0), 0);
  ck_assert_int_eq(w->cluster.nrule_nodes, 64);
  ck_assert_int_eq(morsim_world_set_cluster_rule(w, "p,q", NULL, 0), 0); /* nodes, no rule */
  ck_assert_int_eq(w->cluster.nrule_nodes, 2);
  ck_assert_int_eq(w->cluster.rule, MORSIM__RULE_NONE);
}
END_TEST

/* Too many distinct nodes once explicit ones are added. */
START_TEST(too_many_nodes) {
  char list[64 * 4] = "";
  for (int i = 0; i < 64; i++) snprintf(list + strlen(list), sizeof list - strlen(list), "%sn%d", i ? "," : "", i);
  ck_assert_int_eq(morsim_world_set_cluster_rule(w, list, "hash", 0), 0);
  robot_at("r", 0);
  ck_assert_int_eq(morsim_robot_set_node(w, "r", "another"), 0);
  ck_assert_int_eq(morsim_world_set_cluster_node(w, "n0"), 0);
  fails_with(morsim__cluster_assign(w), MORSIM_EINVAL, "more than 64 nodes");
  ck_assert_ptr_null(w->cluster.owner);
}
END_TEST

START_TEST(setter_ranges) {
  fails_with(morsim_world_set_cluster_domain(w, 233), MORSIM_ERANGE, "0 to 232");
  fails_with(morsim_world_set_cluster_domain(w, -1), MORSIM_ERANGE, "0 to 232");
  ck_assert_int_eq(morsim_world_set_cluster_domain(w, 232), 0);
  ck_assert_int_eq(w->cluster.domain, 232);
  fails_with(morsim_world_set_cluster_time(w, 7, 5), MORSIM_EINVAL, "unknown cluster time mode 7");
  fails_with(morsim_world_set_cluster_time(w, MORSIM_CLUSTER_FREE, 0), MORSIM_ERANGE, "1 to 100000");
  fails_with(morsim_world_set_cluster_time(w, MORSIM_CLUSTER_FREE, 100001), MORSIM_ERANGE, "1 to 100000");
  ck_assert_int_eq(w->cluster.time_mode, MORSIM_CLUSTER_LOCKSTEP);
  ck_assert_int_eq(morsim_world_set_cluster_time(w, MORSIM_CLUSTER_FREE, 12), 0);
  ck_assert_int_eq(w->cluster.time_mode, MORSIM_CLUSTER_FREE);
  ck_assert_int_eq(w->cluster.skew, 12);
  ck_assert_int_eq(morsim_world_set_cluster_time(w, MORSIM_CLUSTER_LOCKSTEP, 0), 0);
  ck_assert_int_eq(w->cluster.time_mode, MORSIM_CLUSTER_LOCKSTEP);
  fails_with(morsim_world_set_cluster_lease(w, 0.05), MORSIM_ERANGE, "0.1 to 60");
  fails_with(morsim_world_set_cluster_lease(w, NAN), MORSIM_ERANGE, "0.1 to 60");
  ck_assert_int_eq(morsim_world_set_cluster_lease(w, 2.5), 0);
  ck_assert(w->cluster.lease == 2.5);
  fails_with(morsim_world_set_cluster_interfaces(w, "eth0, eth1"), MORSIM_EINVAL, "comma-separated");
  fails_with(morsim_world_set_cluster_interfaces(w, "eth0,,eth1"), MORSIM_EINVAL, "comma-separated");
  fails_with(morsim_world_set_cluster_interfaces(w, ",eth0"), MORSIM_EINVAL, "comma-separated");
  ck_assert_int_eq(morsim_world_set_cluster_interfaces(w, "veth0,10.0.0.1"), 0);
  ck_assert_str_eq(w->cluster.interfaces, "veth0,10.0.0.1");
  ck_assert_int_eq(morsim_world_set_cluster_interfaces(w, ""), 0);
  ck_assert_ptr_null(w->cluster.interfaces);
  ck_assert_int_eq(morsim_world_set_cluster_interfaces(w, "lo"), 0); /* freed by world_free */
  /* morsim.h's rule: a success clears the message a failure left */
  robot_at("rn", 0);
  static const char *const what[] = {"node", "domain", "interfaces", "time", "lease", "rule", "robot node"};
  for (int i = 0; i < 7; i++) {
    ck_assert_int_lt(morsim_world_set_cluster_domain(w, 999), 0);
    ck_assert_str_ne(morsim_world_errmsg(w), "");
    int rc = i == 0 ? morsim_world_set_cluster_node(w, "n") :
             i == 1 ? morsim_world_set_cluster_domain(w, 1) :
             i == 2 ? morsim_world_set_cluster_interfaces(w, NULL) :
             i == 3 ? morsim_world_set_cluster_time(w, MORSIM_CLUSTER_LOCKSTEP, 0) :
             i == 4 ? morsim_world_set_cluster_lease(w, 1) :
             i == 5 ? morsim_world_set_cluster_rule(w, "a", "hash", 0) :
             morsim_robot_set_node(w, "rn", "a");
    ck_assert_int_eq(rc, 0);
    ck_assert_msg(strcmp(morsim_world_errmsg(w), "") == 0, "%s left '%s'", what[i], morsim_world_errmsg(w));
  }
}
END_TEST

/* ------------------------------------------------------ the scene file */

static int load(const char *json) { return morsim_world_load_scene(w, json, strlen(json)); }

START_TEST(scene_cluster_block) {
  const char *scene =
      "{\"morsim_scene\": 1, \"cluster\": {\"nodes\": [\"a\", \"b\"], \"rule\": \"grid\", "
      "\"cell\": 5.0, \"time\": \"free\", \"skew\": 9, \"lease\": 2.0, \"domain\": 7},"
      " \"robots\": [{\"name\": \"west\", \"type\": \"ATRV\", \"translate\": [-1, 0, 0]},"
      " {\"name\": \"east\", \"type\": \"ATRV\", \"translate\": [6, 0, 0]},"
      " {\"name\": \"pinned\", \"type\": \"ATRV\", \"node\": \"a\", \"translate\": [6, 0, 0],"
      "  \"components\": [{\"name\": \"pinned.pose\", \"type\": \"Pose\"}]}]}";
  ck_assert_msg(load(scene) == 0, "%s", morsim_world_errmsg(w));
  ck_assert_int_eq(w->cluster.rule, MORSIM__RULE_GRID);
  ck_assert(w->cluster.cell == 5.0);
  ck_assert_int_eq(w->cluster.time_mode, MORSIM_CLUSTER_FREE);
  ck_assert_int_eq(w->cluster.skew, 9);
  ck_assert(w->cluster.lease == 2.0);
  ck_assert_int_eq(w->cluster.domain, 7);
  ck_assert_int_eq(morsim_world_set_cluster_node(w, "b"), 0);
  assign_ok();
  ck_assert_str_eq(owner_of("west"), "b"); /* stripe -1 */
  ck_assert_str_eq(owner_of("east"), "b"); /* stripe 1 */
  ck_assert_str_eq(owner_of("pinned"), "a");
  ck_assert_str_eq(owner_of("pinned.pose"), "a");
}
END_TEST

/* A cluster scene in a world that is not a node runs whole. */
START_TEST(scene_not_a_node_runs_whole) {
  const char *scene =
      "{\"morsim_scene\": 1, \"cluster\": {\"nodes\": [\"a\", \"b\"], \"rule\": \"hash\"},"
      " \"robots\": [{\"name\": \"r0\", \"type\": \"ATRV\", \"node\": \"b\", \"services\": true,"
      "  \"components\": [{\"name\": \"r0.pose\", \"type\": \"Pose\", \"services\": true}]},"
      "  {\"name\": \"r1\", \"type\": \"ATRV\"}]}";
  ck_assert_msg(load(scene) == 0, "%s", morsim_world_errmsg(w));
  ck_assert_int_eq(morsim_world_start(w), 0);
  ck_assert_ptr_null(w->cluster.owner);
  ck_assert_int_eq(w->nsensors, 1); /* r0.pose ticks here */
  ck_assert_str_eq(morsim_robot_node(w, "r0"), "");
  ck_assert_int_eq(morsim_world_step(w, 2), 0);
  const char *a = us_req(w, "1 r0.pose get_local_data");
  ck_assert_msg(strstr(a, "SUCCESS") != NULL, "%s", a);
}
END_TEST

static void scene_fails(const char *cluster_or_robot, int is_robot, const char *needle) {
  char json[1024];
  if (is_robot)
    snprintf(json, sizeof json, "{\"morsim_scene\": 1, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", %s}]}",
             cluster_or_robot);
  else
    snprintf(json, sizeof json, "{\"morsim_scene\": 1, \"cluster\": %s, \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\"}]}",
             cluster_or_robot);
  int rc = load(json);
  const char *m = morsim_world_errmsg(w);
  ck_assert_msg(rc < 0, "loaded: %s", json);
  ck_assert_msg(strstr(m, needle) != NULL, "message '%s' lacks '%s' (%s)", m, needle, json);
  ck_assert_msg(strncmp(m, "scene: ", 7) == 0, "message '%s' is not the loader's", m);
  ck_assert_int_eq(w->nobjects, 0); /* all or nothing */
}

START_TEST(scene_errors) {
  scene_fails("[]", 0, "'cluster' must be an object");
  scene_fails("{\"nodez\": [\"a\"]}", 0, "unknown key 'nodez'");
  scene_fails("{\"nodes\": \"a,b\"}", 0, "'nodes' must be a list of node names");
  scene_fails("{\"nodes\": [\"a\", 3]}", 0, "'nodes' must be a list");
  scene_fails("{\"nodes\": [\"a\", \"b,c\"]}", 0, "'nodes' must be a list");
  scene_fails("{\"nodes\": [\"a\", \"a\"], \"rule\": \"hash\"}", 0, "scene: cluster: cluster nodes: 'a' is given twice");
  scene_fails("{\"nodes\": [\"a b\"]}", 0, "invalid node name 'a b'");
  scene_fails("{\"nodes\": [\"a\"], \"rule\": \"stripes\"}", 0, "'rule' must be \"hash\" or \"grid\"");
  scene_fails("{\"rule\": \"hash\"}", 0, "'rule' needs 'nodes'");
  scene_fails("{\"nodes\": [\"a\"], \"rule\": \"grid\"}", 0, "'cell' is missing");
  scene_fails("{\"nodes\": [\"a\"], \"rule\": \"hash\", \"cell\": 3}", 0, "'cell' is for \"rule\": \"grid\"");
  scene_fails("{\"nodes\": [\"a\"], \"rule\": \"grid\", \"cell\": 0}", 0, "cell must be from 0.001");
  scene_fails("{\"time\": \"sometimes\"}", 0, "'time' must be \"lockstep\" or \"free\"");
  scene_fails("{\"time\": \"lockstep\", \"skew\": 3}", 0, "'skew' is for \"time\": \"free\"");
  scene_fails("{\"time\": \"free\", \"skew\": 2.5}", 0, "'skew' must be an integer from 1 to 100000");
  scene_fails("{\"time\": \"free\", \"skew\": 0}", 0, "'skew' must be an integer from 1 to 100000");
  scene_fails("{\"lease\": 100}", 0, "cluster lease must be from 0.1 to 60");
  scene_fails("{\"lease\": \"long\"}", 0, "'lease' must be a finite number");
  scene_fails("{\"domain\": 300}", 0, "'domain' must be an integer from 0 to 232");
  scene_fails("\"node\": 3", 1, "'node' must be a string");
  scene_fails("\"node\": \"a.b\"", 1, "'node' must be 1 to 31 bytes");
  scene_fails("\"node\": \"\"", 1, "'node' must be 1 to 31 bytes");
}
END_TEST

/* A failed load leaves the cluster configuration as it was. */
START_TEST(scene_failure_restores) {
  ck_assert_int_eq(morsim_world_set_cluster_rule(w, "x", "hash", 0), 0);
  const char *bad =
      "{\"morsim_scene\": 1, \"cluster\": {\"nodes\": [\"a\", \"b\"], \"rule\": \"grid\", \"cell\": 2,"
      " \"time\": \"free\", \"skew\": 4, \"lease\": 3, \"domain\": 9},"
      " \"robots\": [{\"name\": \"r\", \"type\": \"ATRV\", \"node\": \"a\"}, {\"name\": \"s\", \"type\": \"Nope\"}]}";
  ck_assert_int_lt(load(bad), 0);
  ck_assert_int_eq(w->cluster.nrule_nodes, 1);
  ck_assert_str_eq(w->cluster.rule_nodes[0], "x");
  ck_assert_int_eq(w->cluster.rule, MORSIM__RULE_HASH);
  ck_assert_int_eq(w->cluster.time_mode, MORSIM_CLUSTER_LOCKSTEP);
  ck_assert_int_eq(w->cluster.skew, MORSIM_CLUSTER_DEFAULT_SKEW);
  ck_assert(w->cluster.lease == MORSIM_CLUSTER_DEFAULT_LEASE);
  ck_assert_int_eq(w->cluster.domain, 0);
  ck_assert_int_eq(w->cluster.nassigns, 0);
  ck_assert_int_eq(w->nobjects, 0);
}
END_TEST

static Suite *cluster_cfg_suite(void) {
  Suite *s = suite_create("cluster_cfg");
  TCase *tc = tcase_create("cluster_cfg");
  tcase_add_checked_fixture(tc, setup, teardown);
  tcase_add_test(tc, defaults);
  tcase_add_test(tc, hash_rule);
  tcase_add_test(tc, grid_rule);
  tcase_add_test(tc, grid_negative_three);
  tcase_add_test(tc, explicit_wins);
  tcase_add_test(tc, explicit_only);
  tcase_add_test(tc, no_node_no_rule);
  tcase_add_test(tc, components_follow);
  tcase_add_test(tc, not_clustered);
  tcase_add_test(tc, node_names);
  tcase_add_test(tc, rule_errors);
  tcase_add_test(tc, too_many_nodes);
  tcase_add_test(tc, setter_ranges);
  tcase_add_test(tc, scene_cluster_block);
  tcase_add_test(tc, scene_not_a_node_runs_whole);
  tcase_add_test(tc, scene_errors);
  tcase_add_test(tc, scene_failure_restores);
  suite_add_tcase(s, tc);
  return s;
}

int main(void) {
  SRunner *sr = srunner_create(cluster_cfg_suite());
  srunner_run_all(sr, CK_NORMAL);
  int failed = srunner_ntests_failed(sr);
  srunner_free(sr);
  return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
