/* STM32F405RG (the Crazyflie 2.x's processor; QEMU's netduinoplus2): 1 MiB flash at 0x08000000,
   128 KiB SRAM at 0x20000000 (SRAM1 + SRAM2; the 64 KiB CCM is not used). The program takes the
   first half of the flash; the MCU check's test vectors are loaded by QEMU at VECTORS (the
   second half), so one image runs any vector file. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 512K
  RAM : ORIGIN = 0x20000000, LENGTH = 128K
}

_vectors_start = 0x08080000;
_vectors_end = 0x08100000;
