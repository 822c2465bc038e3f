/*
 * Test-only stand-in for Windows' bcryptprimitives.dll under Debian's Wine 8, which lacks it.
 * Rust's std (x86_64-pc-windows-gnu) imports ProcessPrng from it (Windows 10 and later have it);
 * this shim answers with RtlGenRandom (advapi32's SystemFunction036), which Wine has. It is
 * built by tests/test_platforms.py and scripts/cross_test.sh into target/, put on WINEPATH,
 * and never goes into an FMU.
 */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG chunk = length > 0x7fffffff ? 0x7fffffff : (ULONG)length;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
