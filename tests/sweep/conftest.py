"""One Dask LocalCluster for the sweep tests that do not kill its workers.

Starting and stopping a cluster of 2 worker processes costs seconds; test_runner and
test_distributed share this one (each with its own client).  Tests that kill a worker start
their own cluster.  Package scope, not session: an idle cluster still costs about 13 % of a
core (heartbeats of the scheduler, nannies and workers), so it is shut down when the sweep
tests are done.
"""

import pytest


@pytest.fixture(scope="package")
def dask_cluster():
    """A ``local_cluster(2)``: 2 single-threaded worker processes on loopback."""
    pytest.importorskip("distributed")
    from wetgranular.sweep import distributed as wgd

    with wgd.local_cluster(2) as cluster:
        yield cluster
