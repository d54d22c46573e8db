# The same downstream program, built through pkg-config:
#   make                                  # an installed morsim
#   PKG_CONFIG_PATH=/prefix/lib/pkgconfig make
# CC, CFLAGS, CPPFLAGS and LDFLAGS may be overridden on the command line;
# the flags morsim needs are kept apart so that they survive that.
PKG_CONFIG ?= pkg-config
CFLAGS ?= -O2 -g
MORSIM_CFLAGS := $(shell $(PKG_CONFIG) --cflags morsim)
MORSIM_LIBS := $(shell $(PKG_CONFIG) --libs morsim)
WARNINGS = -std=c11 -Wall -Wextra -Werror

all: downstream-pc

downstream-pc: main.c
	$(CC) $(CPPFLAGS) $(WARNINGS) $(CFLAGS) $(MORSIM_CFLAGS) $(LDFLAGS) -o $@ main.c $(MORSIM_LIBS) $(LDLIBS) -lm

check: downstream-pc
	./downstream-pc

clean:
	rm -f downstream-pc

.PHONY: all check clean
