# gdb script (gdb -nx -batch -p PID -x gdb_kill.py): SIGKILLs a running pipeflow at an exact point
# of one of the results store's write transactions, without any hook in pipeflow itself.
# Driven by environment variables (set by kill_resume.py):
#   FK_FUNC   finish | save_checkpoint   the Store method whose transaction is hit
#             (ignored for FK_POINT=db_write)
#   FK_POINT  before_commit  at the entry of Transaction::commit: every statement of the
#                            transaction has run, COMMIT has not (nothing in the WAL yet)
#             wal_write      at the FK_K-th pwrite64 to DB-wal inside the COMMIT: the transaction's
#                            frames are partly written (2 pwrites per frame: header, page)
#             wal_sync       at the fdatasync of DB-wal after the commit frame was written: the
#                            transaction is complete in the file, not yet synced
#             db_write       at the FK_K-th pwrite64 to the database file itself: SQLite is copying
#                            the WAL back into the database (an automatic WAL checkpoint)
#   FK_K      see above (default 1)
#   FK_OUT    a JSON file this script writes: what was hit (run id, step, pwrite size, frames)
# The process is killed with SIGKILL while stopped at the breakpoint, so nothing after that point
# runs. gdb stops all threads at a breakpoint (all-stop mode).
import json
import os
import signal

import gdb

PID = gdb.selected_inferior().pid
FUNC = os.environ.get("FK_FUNC", "finish")
POINT = os.environ.get("FK_POINT", "before_commit")
K = int(os.environ.get("FK_K", "1"))
OUT = os.environ["FK_OUT"]
info = {"func": FUNC, "point": POINT, "k": K, "hit": False}

gdb.execute("set pagination off")
gdb.execute("set confirm off")


def frames(limit=120):
    names = []
    f = gdb.newest_frame()
    while f is not None and len(names) < limit:
        try:
            names.append(str(f.name()))
            f = f.older()
        except gdb.error:
            break
    return names


def inside(func):
    return any(f"Store::{func}" in n for n in frames())


def store_ops():
    return sorted({n.split("(")[0].split("::")[-1] for n in frames() if "db::Store::" in n})


def fd_path(fd):
    try:
        return os.readlink(f"/proc/{PID}/fd/{fd}")
    except OSError:
        return "?"


def read_string(reg):
    ptr = int(gdb.parse_and_eval(f"*(unsigned long*){reg}"))
    size = int(gdb.parse_and_eval(f"*(unsigned long*)({reg} + 8)"))
    return bytes(gdb.selected_inferior().read_memory(ptr, min(size, 200))).decode(errors="replace")


def kill_now():
    info["hit"] = True
    with open(OUT, "w") as f:
        json.dump(info, f)
    os.kill(PID, signal.SIGKILL)
    try:
        gdb.execute("kill")
    except gdb.error:
        pass


try:
    if POINT == "db_write":
        bp = gdb.Breakpoint("pwrite64", internal=True)
        n = 0
        while True:
            gdb.execute("continue")
            fd = int(gdb.parse_and_eval("$rdi"))
            path = fd_path(fd)
            if path.endswith(("-wal", "-shm", "-journal")) or not path.startswith("/"):
                continue
            n += 1
            if n == K:
                info.update(fd_path=path, bytes=int(gdb.parse_and_eval("$rdx")),
                            offset=int(gdb.parse_and_eval("$rcx")), inside=store_ops())
                kill_now()
                break
    else:
        entry = gdb.Breakpoint(f"pipeflow::db::Store::{FUNC}", internal=True)
        gdb.execute("continue")
        info["run_id"] = read_string("$rsi")
        if FUNC == "save_checkpoint":
            info["step"] = int(gdb.parse_and_eval("$rdx"))
        entry.delete()
        thread = gdb.selected_thread().num
        if POINT == "before_commit":
            bp = gdb.Breakpoint("pipeflow::db::Transaction::commit", internal=True)
            bp.thread = thread
            gdb.execute("continue")
            info["inside"] = store_ops()
            kill_now()
        elif POINT in ("wal_write", "wal_sync"):
            writes = gdb.Breakpoint("pwrite64", internal=True)
            writes.thread = thread
            syncs = gdb.Breakpoint("fdatasync", internal=True)
            syncs.thread = thread
            n = 0
            commit_written = False
            while True:
                gdb.execute("continue")
                fd = int(gdb.parse_and_eval("$rdi"))
                path = fd_path(fd)
                if not path.endswith("-wal"):
                    continue
                if not inside(FUNC):  # the transaction ended before the point: kill here anyway
                    info["missed"] = True
                    kill_now()
                    break
                frame = gdb.selected_frame().name() or ""
                if "pwrite" in frame:
                    size = int(gdb.parse_and_eval("$rdx"))
                    n += 1
                    if POINT == "wal_write" and n == K and not commit_written:
                        info.update(fd_path=path, bytes=size, offset=int(gdb.parse_and_eval("$rcx")),
                                    inside=store_ops())
                        kill_now()
                        break
                    if size == 24:  # a frame header: bytes 4..7 (big-endian) != 0 marks the commit frame
                        hdr = bytes(gdb.selected_inferior().read_memory(int(gdb.parse_and_eval("$rsi")), 24))
                        commit_written = commit_written or int.from_bytes(hdr[4:8], "big") != 0
                elif POINT == "wal_sync" and commit_written:
                    info.update(fd_path=path, pwrites=n, inside=store_ops())
                    kill_now()
                    break
        else:
            raise RuntimeError(f"unknown FK_POINT {POINT}")
except gdb.error as e:  # e.g. the process exited before the point was reached
    info["error"] = str(e)

if not info["hit"]:
    with open(OUT, "w") as f:
        json.dump(info, f)
