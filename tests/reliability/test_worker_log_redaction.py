"""A spawned eval worker masks secrets in what it logs, as the CLI's own handlers do."""

import logging
import multiprocessing as mp

from openfmnav.eval.worker import _redact_worker_logs

SECRET = "sk-proj-" + "A1b2C3d4E5f6G7h8J9k0LmNoPq"


def _log_in_fresh_process(queue: "mp.Queue[str]") -> None:
    import io

    stream = io.StringIO()
    logging.getLogger().addHandler(logging.StreamHandler(stream))
    _redact_worker_logs()
    logging.getLogger("openfmnav.test").warning("server said: Incorrect API key %s", SECRET)
    queue.put(stream.getvalue())


def test_a_spawned_worker_masks_a_key_in_its_log_lines():
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    proc = ctx.Process(target=_log_in_fresh_process, args=(queue,))
    proc.start()
    text = queue.get(timeout=60)
    proc.join(timeout=30)
    assert "Incorrect API key" in text
    assert SECRET not in text and "A1b2C3d4E5f6G7h8" not in text


def test_the_last_resort_handler_gets_the_filter_too():
    _redact_worker_logs()
    assert logging.lastResort is not None
    record = logging.LogRecord("x", logging.WARNING, __file__, 1, "key %s", (SECRET,), None)
    assert logging.lastResort.filter(record)
    assert SECRET not in record.getMessage()
