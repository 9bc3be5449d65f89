/* QEMU mps2-an386 (Cortex-M4F): ssram1 at 0x0 (4 MiB, used as flash), ssram23 at 0x2000_0000 (4 MiB).
   Deliberately restricted to a realistic MCU: 1 MiB flash, 256 KiB RAM. The linker rejects anything larger. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 256K
}
