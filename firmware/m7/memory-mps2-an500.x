/* QEMU mps2-an500 (Cortex-M7): ZBT SSRAM1 at 0x0000_0000 (4 MB, code) and SSRAM2/3 at
   0x2000_0000 (4 MB, data), as QEMU's hw/arm/mps2.c maps them. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
