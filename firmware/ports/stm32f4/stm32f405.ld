/* stm32f405.ld - STM32F405RG: 1 MiB flash at 0x08000000, 128 KiB SRAM at 0x20000000 (the 64 KiB
 * CCM RAM is unused). The build enforces this firmware's own budget (64 KiB flash, 32 KiB static
 * RAM including the stack) in firmware.mk. .bss and the stack are NOLOAD sections of their own:
 * QEMU otherwise tries to zero .bss at its flash load address and silently fails. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}
ENTRY(Reset_Handler)
STACK_SIZE = 0x1000;

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
  .text : { *(.text*) *(.rodata*) . = ALIGN(4); } > FLASH
  .ARM.exidx : { *(.ARM.exidx*) } > FLASH
  _sidata = LOADADDR(.data);
  .data : { . = ALIGN(4); _sdata = .; *(.data*) . = ALIGN(4); _edata = .; } > RAM AT > FLASH
  .bss (NOLOAD) : { . = ALIGN(4); _sbss = .; *(.bss*) *(COMMON) . = ALIGN(4); _ebss = .; } > RAM
  .stack (NOLOAD) : { . = ALIGN(8); _sstack = .; . = . + STACK_SIZE; . = ALIGN(8); _estack = .; } > RAM
}
