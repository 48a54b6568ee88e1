# fixel's port layer: panel drivers (port/panel), the Linux port over
# spidev and libgpiod (port/linux, build/fixel-panel), the simulated panel
# in fixel-sim, and their tests (build/fixel-port-tests). Included from the
# top-level Makefile, whose variables (B, CC, ALL_CFLAGS, ...) it uses.
#
#   make build/fixel-panel        the Linux program (needs libgpiod-dev)
#   make build/fixel-port-tests   panel tables, simulated panel, Linux port
#   make port-check               run them (tests/port.sh)

PANEL_SRC := $(sort $(wildcard port/panel/*.c))
PANEL_OBJ := $(PANEL_SRC:%.c=$(B)/%.o)
SIMPANEL_OBJ := $(B)/sim/panel.o $(B)/sim/panelsim.o

# fixel-sim --panel
$(B)/fixel-sim: $(SIMPANEL_OBJ) $(PANEL_OBJ)

# ---- libgpiod: 1.x or 2.x API, from the major of the pkg-config version
GPIOD_VERSION := $(shell $(PKG_CONFIG) --modversion libgpiod 2>/dev/null)
GPIOD_MAJOR := $(firstword $(subst ., ,$(GPIOD_VERSION)))
GPIOD_CFLAGS := $(shell $(PKG_CONFIG) --cflags libgpiod 2>/dev/null)
GPIOD_LIBS := $(shell $(PKG_CONFIG) --libs libgpiod 2>/dev/null)
GPIOD_LIBDIR := $(shell $(PKG_CONFIG) --variable=libdir libgpiod 2>/dev/null)
GPIOD_SRC := port/linux/gpio_v$(if $(filter 1,$(GPIOD_MAJOR)),1,2).c
LINUX_SRC := port/linux/spidev.c port/linux/board.c port/linux/gpio_common.c $(GPIOD_SRC)
LINUX_OBJ := $(LINUX_SRC:%.c=$(B)/%.o)
GPIOD_MISSING := libgpiod not found by $(PKG_CONFIG) (version '$(GPIOD_VERSION)'): \
    apt-get install libgpiod-dev pkg-config

ifneq ($(GPIOD_MAJOR),)
all: $(B)/fixel-panel
$(LINUX_OBJ) $(B)/port/linux/main.o: ALL_CFLAGS += $(GPIOD_CFLAGS) -DFXL_GPIOD_MAJOR=$(GPIOD_MAJOR)
$(B)/fixel-panel: $(B)/port/linux/main.o $(LINUX_OBJ) $(PANEL_OBJ) $(B)/sim/load.o $(B)/libfixel.a
	$(CC) $(ALL_CFLAGS) $^ -o $@ $(ALL_LDFLAGS) $(GPIOD_LIBS) -pthread
else
# without libgpiod: `make` skips fixel-panel; asking for it says why
.PHONY: $(B)/fixel-panel $(B)/fixel-port-tests $(B)/fixel-panel-fake
$(B)/fixel-panel $(B)/fixel-port-tests $(B)/fixel-panel-fake:
	@echo "$(GPIOD_MISSING)" >&2; exit 1
all: gpiod-note
.PHONY: gpiod-note
gpiod-note:
	@echo "note: $(B)/fixel-panel not built: $(GPIOD_MISSING)" >&2
endif

# ---- tests: the real libgpiod (static archive, so that its system calls
# can be wrapped) with open/ioctl/... routed into a fake kernel that drives
# the simulated panel (tests/port/fakedev.c).
PORT_TEST_SRC := $(sort $(wildcard tests/port/*.c))
PORT_TEST_OBJ := $(PORT_TEST_SRC:%.c=$(B)/%.o) $(B)/tests/testutil.o
PORT_WRAP := open close read ioctl lstat stat access scandir nanosleep
PORT_TEST_LDFLAGS := $(foreach f,$(PORT_WRAP),-Wl,--wrap=$(f))
ifneq ($(GPIOD_MAJOR),)
$(PORT_TEST_OBJ): ALL_CFLAGS += $(GPIOD_CFLAGS) -DFXL_GPIOD_MAJOR=$(GPIOD_MAJOR) -Iport/linux
$(B)/fixel-port-tests: $(B)/tests/runner.o $(PORT_TEST_OBJ) $(LINUX_OBJ) $(SIMPANEL_OBJ) \
        $(PANEL_OBJ) $(SIMLIB_OBJ) $(B)/libfixel.a
	@test -f $(GPIOD_LIBDIR)/libgpiod.a || { echo "$(GPIOD_LIBDIR)/libgpiod.a missing: the port \
	tests link libgpiod statically (apt-get install libgpiod-dev)" >&2; exit 1; }
	$(CC) $(ALL_CFLAGS) $^ $(GPIOD_LIBDIR)/libgpiod.a -o $@ $(ALL_LDFLAGS) $(PORT_TEST_LDFLAGS) -lm -pthread

# fixel-panel's own main on the fake kernel (tests/port.sh)
$(B)/tests/port/fake/main_hook.o: ALL_CFLAGS += $(GPIOD_CFLAGS)
$(B)/fixel-panel-fake: $(B)/port/linux/main.o $(B)/tests/port/fake/main_hook.o \
        $(B)/tests/port/fakedev.o $(LINUX_OBJ) $(PANEL_OBJ) $(SIMPANEL_OBJ) $(SIMLIB_OBJ) $(B)/libfixel.a
	$(CC) $(ALL_CFLAGS) $^ $(GPIOD_LIBDIR)/libgpiod.a -o $@ $(ALL_LDFLAGS) $(PORT_TEST_LDFLAGS) -pthread
endif

.PHONY: port-check
port-check: $(B)/fixel-port-tests $(B)/fixel-panel-fake $(B)/fixel-sim
	B=$(B) sh tests/port.sh

# ---- Cortex-M panel firmware (port/cortex-m/panel_main.c) ---------------
# The ST7789 driver through the board interface (port/cortex-m/board.h):
# FWP_SCENE on the QEMU board, whose SPI is the simulated panel (checked
# against fixel-sim --panel by tests/panelfw.sh), and the same firmware on
# board_template.c, the starting point of a real board, for its size.
#
#   make firmware         .elf, .bin and .hex (QEMU board with and without
#                         DMA, template board)
#   make firmware-size    arm-none-eabi-size of the ELFs and the driver objects
#   make panelfw-check    tests/panelfw.sh
FWP_CFG ?= cortex-m0-Os
FWP_SCENE ?= peer/sphere
ARM_OBJCOPY ?= arm-none-eabi-objcopy
FWP_DIR := $(FW_DIR)/panel/$(FWP_CFG)
FWP_NAME := $(notdir $(FWP_SCENE))
FWP_PANEL_OBJ := $(FWP_DIR)/panel/panel.o $(FWP_DIR)/panel/st7789.o
FWP_COMMON := $(FWP_PANEL_OBJ) $(FWP_DIR)/board_io.o $(FW_PORT_OBJ:%=$(FW_DIR)/$(FWP_CFG)/port/%.o) \
              $(FW_DIR)/$(FWP_CFG)/scene/$(FWP_SCENE).o $(FW_DIR)/$(FWP_CFG)/libfixel.a
FWP_QEMU := $(FWP_DIR)/$(FWP_NAME)-st7789-qemu
FWP_QEMU_SYNC := $(FWP_DIR)/$(FWP_NAME)-st7789-qemu-nodma
FWP_TEMPLATE := $(FWP_DIR)/$(FWP_NAME)-st7789-template
fwp_cflags = $(call fw_port_cflags,$(FWP_CFG)) -DFX_FW_BAND_LINES=$(FW_BAND)

$(FWP_DIR)/panel/%.o: port/panel/%.c
	@mkdir -p $(@D)
	$(ARM_CC) $(fwp_cflags) -MMD -MP -c $< -o $@
$(FWP_DIR)/sim/panel.o: sim/panel.c
	@mkdir -p $(@D)
	$(ARM_CC) $(fwp_cflags) -MMD -MP -c $< -o $@
$(FWP_DIR)/%.o: port/cortex-m/%.c
	@mkdir -p $(@D)
	$(ARM_CC) $(fwp_cflags) -MMD -MP -c $< -o $@
$(FWP_DIR)/main-dma.o: port/cortex-m/panel_main.c $(FW_DIR)/scene/$(FWP_SCENE).h
	@mkdir -p $(@D)
	$(ARM_CC) $(fwp_cflags) -DFX_FW_DMA=1 -include $(FW_DIR)/scene/$(FWP_SCENE).h -MMD -MP -c $< -o $@
$(FWP_DIR)/main-sync.o: port/cortex-m/panel_main.c $(FW_DIR)/scene/$(FWP_SCENE).h
	@mkdir -p $(@D)
	$(ARM_CC) $(fwp_cflags) -DFX_FW_DMA=0 -include $(FW_DIR)/scene/$(FWP_SCENE).h -MMD -MP -c $< -o $@

$(FWP_QEMU).elf: $(FWP_DIR)/main-dma.o $(FWP_DIR)/board_qemu.o $(FWP_DIR)/sim/panel.o $(FWP_COMMON) \
        $(FW_LDSCRIPT)
	$(ARM_CC) $(call fw_arch,$(FWP_CFG)) $(FW_LDFLAGS) -Wl,-Map=$(@:.elf=.map) $(filter %.o %.a,$^) -o $@
$(FWP_QEMU_SYNC).elf: $(FWP_DIR)/main-sync.o $(FWP_DIR)/board_qemu.o $(FWP_DIR)/sim/panel.o \
        $(FWP_COMMON) $(FW_LDSCRIPT)
	$(ARM_CC) $(call fw_arch,$(FWP_CFG)) $(FW_LDFLAGS) -Wl,-Map=$(@:.elf=.map) $(filter %.o %.a,$^) -o $@
$(FWP_TEMPLATE).elf: $(FWP_DIR)/main-sync.o $(FWP_DIR)/board_template.o $(FWP_COMMON) $(FW_LDSCRIPT)
	$(ARM_CC) $(call fw_arch,$(FWP_CFG)) $(FW_LDFLAGS) -Wl,-Map=$(@:.elf=.map) $(filter %.o %.a,$^) -o $@
%.bin: %.elf
	$(ARM_OBJCOPY) -O binary $< $@
%.hex: %.elf
	$(ARM_OBJCOPY) -O ihex $< $@

.PHONY: firmware firmware-size
firmware: $(foreach f,$(FWP_QEMU) $(FWP_QEMU_SYNC) $(FWP_TEMPLATE),$(f).elf $(f).bin $(f).hex)
firmware-size: $(FWP_QEMU).elf $(FWP_TEMPLATE).elf $(FWP_PANEL_OBJ) $(FWP_DIR)/board_io.o
	$(ARM_SIZE) $^

.PHONY: panelfw-check
panelfw-check:
	B=$(B) MAKE=$(MAKE) sh tests/panelfw.sh
