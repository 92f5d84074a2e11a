"""The web app's server: sessions stepping scenes for pages, over one WebSocket each.

A server steps at the pace of its pages (a rate, the pages' acknowledgements), with pauses
between steps. GNU OpenMP's idle threads (numba's, CHOLMOD's) spin for their next parallel
region through such pauses for some 10-20 ms (300,000 turns, its default): a server
streaming a 317x317 cloth kept a core 70-80 % busy waiting, a core that the browser on the
same machine, or the other sessions of a class, then lack. With 10,000 turns the threads sleep
between frames (20 % of a core at 15 ms pauses). Back-to-back stepping (``fosssim run``, the
benchmarks) keeps the default: there the spinning is what makes a second thread pay. Set
here, before anything loads the library, for every process that serves.
"""

import os

os.environ.setdefault("GOMP_SPINCOUNT", "10000")
