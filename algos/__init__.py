"""dpig-repro: a reproduction of "Deterministic Policy Imitation Gradient Algorithm" (DPIG)."""

import os

# PyTorch's CPU allocator asks the kernel for transparent huge pages for buffers of 2 MB and more
# when this is set (read once, at its first allocation, so it is set here, before any): the 2x1000
# nets' weights, gradients and optimiser state then cost fewer TLB misses; the DPIG update at the
# paper's widths is ~8% faster (README, Performance). It changes no result. THP_MEM_ALLOC_ENABLE=0 turns it off.
os.environ.setdefault("THP_MEM_ALLOC_ENABLE", "1")
