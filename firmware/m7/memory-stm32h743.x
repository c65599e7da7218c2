/* STM32H743: 2 MB flash (two banks) at 0x0800_0000; of its 1 MB of RAM, the 512 KB AXI SRAM
   at 0x2400_0000 holds data and the stack (DTCM, SRAM1-4 stay free). Sized, not run. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 2M
  RAM   : ORIGIN = 0x24000000, LENGTH = 512K
}
