# fixel on Cortex-M: the scene compiler (host) and the QEMU mps2-an385
# firmware. Included at the end of the top-level Makefile, whose variables
# (B, CC, WARN, LIB_SRC, ALL_CFLAGS, ...) it uses; port/cortex-m/README.md
# has the whole story.
#
#   make build/fixel-scene2c                     the host tool (also part of `all`)
#   make fw                                      every FW_SCENES x cortex-m0, cortex-m3, -O2
#   make build/fw/cortex-m0/peer/sphere.elf      scenes/peer/sphere.scene for one CPU
#   make build/fw/cortex-m3-Os/demo-phong.elf    -Os, every object drawn phong
#   make fw-run FW_ELF=build/fw/cortex-m0/demo.elf   run it in QEMU (frame beside the ELF)
#   make fw-size                                 arm-none-eabi-size of the Cortex-M0 -Os builds
#   make fw-nofloat                              no floating-point routine in any fw ELF
#   make qemu-check                              tests/qemu.sh: every case bit-exact in QEMU
#
# ELF names: $(B)/fw/CONFIG/SCENE[-SHADING].elf, where CONFIG is cortex-m0,
# cortex-m3 (-O2) or cortex-m0-Os, cortex-m3-Os; SCENE is a path below
# FW_SCENE_DIR without .scene; SHADING (flat, gouraud, phong) overrides every
# object's shading (FX_FW_SHADING). Each CONFIG has its own library build,
# $(B)/fw/CONFIG/libfixel.a from $(B)/fw/CONFIG/lib/*.o; the host build in
# $(B) is not touched. The generated scenes are shared by all CONFIGs:
# $(B)/fw/scene/SCENE.{c,h,d}.
#
# $(B)/fw/host/SCENE[-SHADING].elf is the same firmware main.c built for the
# host with the host library: tests/qemu.sh compares its frame with
# fixel-sim's, which proves the compiled-in scene equals the loaded one.

ARM_CC ?= arm-none-eabi-gcc
ARM_AR ?= arm-none-eabi-ar
ARM_NM ?= arm-none-eabi-nm
ARM_SIZE ?= arm-none-eabi-size
QEMU ?= qemu-system-arm
# Added to every Cortex-M compile (the host's CPPFLAGS/CFLAGS are not, since
# they may hold host-only options); e.g. ARM_CPPFLAGS=-DFX_NO_ASSERT.
ARM_CPPFLAGS ?=
ARM_CFLAGS ?=
# Lines per band of the firmware's line buffer (FX_FW_BAND_LINES).
FW_BAND ?= 16
FW_SCENE_DIR ?= scenes
FW_SCENES ?= peer/sphere peer/trio demo dense
FW_ELF ?= $(FW_DIR)/cortex-m0/peer/sphere.elf
QEMU_FLAGS ?= -M mps2-an385 -cpu cortex-m3 -nographic \
              -semihosting-config enable=on,target=native -icount shift=0,align=off,sleep=off

FW_DIR := $(B)/fw
FW_CPUS := cortex-m0 cortex-m3
FW_CONFIGS := $(FW_CPUS) $(FW_CPUS:%=%-Os)
FW_SHADES := own flat gouraud phong
FW_PORT_OBJ := startup systick
FW_LDSCRIPT := port/cortex-m/mps2-an385.ld

# The port is held to sign-conversion warnings too; the library keeps its
# own warning set.
FW_WARN := $(filter-out -Wno-sign-conversion,$(WARN))
FW_BASE := -std=c11 -g -Iinclude -mthumb -ffunction-sections -fdata-sections
fw_cpu = $(patsubst %-Os,%,$(1))
fw_opt = $(if $(filter %-Os,$(1)),-Os,-O2)
fw_arch = -mcpu=$(call fw_cpu,$(1)) $(call fw_opt,$(1))
fw_lib_cflags = $(call fw_arch,$(1)) $(FW_BASE) $(WARN) $(ARM_CPPFLAGS) $(ARM_CFLAGS)
fw_port_cflags = $(call fw_arch,$(1)) $(FW_BASE) $(FW_WARN) -Iport/cortex-m $(ARM_CPPFLAGS) $(ARM_CFLAGS)
FW_LDFLAGS := -mthumb -nostartfiles -T $(FW_LDSCRIPT) --specs=nano.specs --specs=rdimon.specs \
              -Wl,--gc-sections
fw_suffix = $(if $(filter own,$(1)),,-$(1))
fw_shading = $(if $(filter own,$(1)),-1,$(if $(filter flat,$(1)),FX_SHADE_FLAT,$(if \
             $(filter gouraud,$(1)),FX_SHADE_GOURAUD,FX_SHADE_PHONG)))
# per-ELF main.c options; $(2) is the make stem (SCENE), $(1) the shading
fw_main_defs = -DFX_FW_BAND_LINES=$(FW_BAND) -DFX_FW_SHADING=$(call fw_shading,$(1)) \
               '-DFX_FW_OUTPUT="$(notdir $(2))$(call fw_suffix,$(1)).ppm"' \
               -include $(FW_DIR)/scene/$(2).h

.PHONY: fw fw-size fw-run fw-nofloat qemu-check

all: $(B)/fixel-scene2c

# ---- host: the scene compiler ------------------------------------------
$(B)/fixel-scene2c: $(B)/tools/scene2c.o $(B)/sim/load.o $(B)/libfixel.a
	$(CC) $(ALL_CFLAGS) $^ -o $@ $(ALL_LDFLAGS)

# SCENE.c and SCENE.h are written together; SCENE.d lists the meshes read.
$(FW_DIR)/scene/%.c $(FW_DIR)/scene/%.h: $(FW_SCENE_DIR)/%.scene $(B)/fixel-scene2c
	@mkdir -p $(@D)
	$(B)/fixel-scene2c $< -o $(FW_DIR)/scene/$*.c --header $(FW_DIR)/scene/$*.h \
	    --depfile $(FW_DIR)/scene/$*.d

# Files reached only through pattern rules are intermediate, and make would
# delete them after the link; .PRECIOUS takes the rules' target patterns.
.PRECIOUS: $(FW_DIR)/scene/%.c $(FW_DIR)/scene/%.h

# ---- Cortex-M: library, port and scene objects per CONFIG --------------
define fw_config_rules
$(FW_DIR)/$(1)/lib/%.o: src/%.c
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(call fw_lib_cflags,$(1)) -MMD -MP -c $$< -o $$@

$(FW_DIR)/$(1)/libfixel.a: $(LIB_SRC:src/%.c=$(FW_DIR)/$(1)/lib/%.o)
	rm -f $$@
	$$(ARM_AR) rcs $$@ $$^

$(FW_DIR)/$(1)/port/%.o: port/cortex-m/%.c
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(call fw_port_cflags,$(1)) -MMD -MP -c $$< -o $$@

$(FW_DIR)/$(1)/scene/%.o: $(FW_DIR)/scene/%.c
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(call fw_port_cflags,$(1)) -MMD -MP -c $$< -o $$@

.PRECIOUS: $(FW_DIR)/$(1)/port/%.o $(FW_DIR)/$(1)/scene/%.o
endef

# ---- Cortex-M: main.o and the ELF per CONFIG and SHADING ----------------
define fw_elf_rules
$(FW_DIR)/$(1)/main/%$(call fw_suffix,$(2)).o: port/cortex-m/main.c $(FW_DIR)/scene/%.h
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(call fw_port_cflags,$(1)) $$(call fw_main_defs,$(2),$$*) -MMD -MP -c $$< -o $$@

$(FW_DIR)/$(1)/%$(call fw_suffix,$(2)).elf: $(FW_DIR)/$(1)/main/%$(call fw_suffix,$(2)).o \
        $(FW_DIR)/$(1)/scene/%.o $(FW_PORT_OBJ:%=$(FW_DIR)/$(1)/port/%.o) \
        $(FW_DIR)/$(1)/libfixel.a $(FW_LDSCRIPT)
	@mkdir -p $$(@D)
	$$(ARM_CC) $$(call fw_arch,$(1)) $$(FW_LDFLAGS) -Wl,-Map=$$(@:.elf=.map) \
	    $$(filter %.o %.a,$$^) -o $$@

.PRECIOUS: $(FW_DIR)/$(1)/main/%$(call fw_suffix,$(2)).o
endef

# ---- host build of the firmware (equivalence test) ---------------------
define fw_host_rules
$(FW_DIR)/host/main/%$(call fw_suffix,$(1)).o: port/cortex-m/main.c $(FW_DIR)/scene/%.h
	@mkdir -p $$(@D)
	$$(CC) $$(ALL_CFLAGS) -Iport/cortex-m $$(call fw_main_defs,$(1),$$*) -MMD -MP -c $$< -o $$@

$(FW_DIR)/host/%$(call fw_suffix,$(1)).elf: $(FW_DIR)/host/main/%$(call fw_suffix,$(1)).o \
        $(FW_DIR)/host/scene/%.o $(FW_DIR)/host/port/host.o $(B)/libfixel.a
	@mkdir -p $$(@D)
	$$(CC) $$(ALL_CFLAGS) $$^ -o $$@ $$(ALL_LDFLAGS)

.PRECIOUS: $(FW_DIR)/host/main/%$(call fw_suffix,$(1)).o
endef

$(FW_DIR)/host/scene/%.o: $(FW_DIR)/scene/%.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -MMD -MP -c $< -o $@

.PRECIOUS: $(FW_DIR)/host/scene/%.o

$(FW_DIR)/host/port/host.o: port/cortex-m/host.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -Iport/cortex-m -MMD -MP -c $< -o $@

$(foreach c,$(FW_CONFIGS),$(eval $(call fw_config_rules,$(c))))
$(foreach c,$(FW_CONFIGS),$(foreach s,$(FW_SHADES),$(eval $(call fw_elf_rules,$(c),$(s)))))
$(foreach s,$(FW_SHADES),$(eval $(call fw_host_rules,$(s))))

# ---- convenience targets ------------------------------------------------
fw: $(foreach c,$(FW_CPUS),$(FW_SCENES:%=$(FW_DIR)/$(c)/%.elf))

fw-size: $(FW_SCENES:%=$(FW_DIR)/cortex-m0-Os/%.elf) $(FW_DIR)/cortex-m0-Os/libfixel.a
	$(ARM_SIZE) -t $(FW_DIR)/cortex-m0-Os/libfixel.a | tail -n 1
	$(ARM_SIZE) $(FW_SCENES:%=$(FW_DIR)/cortex-m0-Os/%.elf)

fw-nofloat: fw
	NM=$(ARM_NM) sh port/cortex-m/check-nofloat.sh \
	    $(foreach c,$(FW_CPUS),$(FW_SCENES:%=$(FW_DIR)/$(c)/%.elf))

# The frame lands beside the ELF (semihosting writes in QEMU's directory).
fw-run: $(FW_ELF)
	cd $(dir $(FW_ELF)) && $(QEMU) $(QEMU_FLAGS) -kernel $(notdir $(FW_ELF))

qemu-check:
	B=$(B) QEMU=$(QEMU) ARM_CC=$(ARM_CC) ARM_NM=$(ARM_NM) MAKE=$(MAKE) sh tests/qemu.sh
