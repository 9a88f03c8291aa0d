#pragma once
// Heap settings for a process that repeats the same per-frame / per-footstep work.

namespace footfall {

/// Keeps freed heap memory inside the process for reuse instead of handing it back to the
/// kernel, so that the next frame's or replan's buffers of the same sizes are not page-faulted
/// in again. With glibc's defaults every buffer above its mmap threshold (128 KiB, raised
/// dynamically) is mapped and unmapped per call and the top of the heap is trimmed as soon as
/// a few MiB are free; a segmentation of a 400 x 400 map then takes ~350 fresh pages per call,
/// and a page fault costs 10-20 us on a virtual machine. This is the usual setting for real-time
/// loops: buffers below 32 MiB come from the heap, and the heap is never trimmed; buffers of
/// 32 MiB and more (fusion volumes, allocated once) are still mapped on their own. The process
/// keeps its high-water mark of heap memory.
///
/// Returns false where it does not apply (not glibc, or an allocator that replaces malloc, as
/// under AddressSanitizer). Called at the start of the `footfall` tool and of the peer
/// benchmarks, so both sides of a comparison run with the same allocator. The environment
/// variable FOOTFALL_MALLOC_DEFAULTS=1 leaves the allocator's defaults in place.
bool retainFreedHeapMemory();

}  // namespace footfall
