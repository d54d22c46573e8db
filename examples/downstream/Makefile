# The same downstream program, built through pkg-config:
#   make                                  # an installed morsim
#   PKG_CONFIG_PATH=/prefix/lib/pkgconfig make
PKG_CONFIG ?= pkg-config
CFLAGS ?= -O2 -g
CFLAGS += -std=c11 -Wall -Wextra -Werror $(shell $(PKG_CONFIG) --cflags morsim)
LDLIBS += $(shell $(PKG_CONFIG) --libs morsim) -lm

all: downstream-pc

downstream-pc: main.c
	$(CC) $(CPPFLAGS) $(CFLAGS) $(LDFLAGS) -o $@ main.c $(LDLIBS)

check: downstream-pc
	./downstream-pc

clean:
	rm -f downstream-pc

.PHONY: all check clean
