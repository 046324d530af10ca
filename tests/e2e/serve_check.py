#!/usr/bin/env python3
"""serve_check.py VP CLIENT INPROCESS OUTDIR: `rtgs-vp serve` end to end.

1. The demo application through serve gives the same lines (images, modelled cycles, device
   counters, host time) as the same application in-process.
2. A client that dies right after a doorbell is reported, the device settles, the next client
   runs.
3. Malformed, truncated, oversized, wrong-version and out-of-device messages each get a clear
   error; the server keeps serving; a refused or truncated write changes nothing.
4. serve.json lists every client and how it ended.
"""
import atexit, json, os, socket, struct, subprocess, sys, time

vp, client, inproc, out = sys.argv[1:5]
os.makedirs(out, exist_ok=True)
sock = os.path.join(out, "vp.sock")
if os.path.exists(sock):
    os.unlink(sock)
MAGIC, VER = 0x57475452, 1
HELLO, REG_READ, REG_WRITE, MEM_READ, MEM_WRITE, BYE = 1, 2, 3, 4, 5, 12
ERROR = 0xFF

def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)

demo_args = ["--frames", "3", "--size", "64x48", "--gaussians", "1500"]
ref = subprocess.run([inproc] + demo_args, capture_output=True, text=True, timeout=300)
if ref.returncode != 0:
    fail(f"in-process demo failed: {ref.stderr}")

n_clients = 14
log = open(os.path.join(out, "serve.log"), "w")
srv = subprocess.Popen([vp, "serve", "--socket", sock, "--clients", str(n_clients), "--out", out,
                        "--message-timeout", "1"], stdout=log, stderr=subprocess.STDOUT, text=True)
atexit.register(lambda: srv.poll() is None and srv.kill())  # never leave a server behind
for _ in range(200):
    if os.path.exists(sock):
        break
    time.sleep(0.05)
else:
    fail("the server did not create its socket")

def run_client(*extra):
    return subprocess.run([client, sock] + demo_args + list(extra), capture_output=True, text=True, timeout=300)

# 1. same lines as in-process
r = run_client()
if r.returncode != 0:
    fail(f"demo through serve failed: {r.stderr}")
if r.stdout != ref.stdout:
    fail("serve and in-process differ:\n--- in-process\n" + ref.stdout + "--- serve\n" + r.stdout)
print(f"ok: serve == in-process ({len(r.stdout.splitlines())} lines)")

# 2. a client dying mid-frame
r = run_client("--crash-in-frame", "1")
if r.returncode == 0:
    fail("the crashing client did not crash")
r = run_client()
if r.returncode != 0 or r.stdout.count("frame ") != 3:
    fail(f"the client after the crash did not run: {r.stdout} {r.stderr}")
print("ok: a client killed mid-frame; the next one ran")

# 3. raw messages
def conn():
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.settimeout(30)
    s.connect(sock)
    return s

def send(s, typ, payload=b"", tag=1, magic=MAGIC, ver=VER, length=None):
    s.sendall(struct.pack("<IHHII", magic, ver, typ, len(payload) if length is None else length, tag) + payload)

def recv(s):
    hdr = b""
    while len(hdr) < 16:
        try:
            k = s.recv(16 - len(hdr))
        except ConnectionResetError:  # closed with our unread payload in its buffer
            return None, None
        if not k:
            return None, None
        hdr += k
    magic, ver, typ, length, tag = struct.unpack("<IHHII", hdr)
    body = b""
    while len(body) < length:
        k = s.recv(length - len(body))
        if not k:
            break
        body += k
    return typ, body

def hello(s):
    send(s, HELLO, struct.pack("<II48s", os.getpid(), 0, b"serve_check"))
    typ, body = recv(s)
    if typ != (HELLO | 0x80):
        fail(f"HELLO not answered: {typ} {body}")

def expect_error(what, s, needle):
    typ, body = recv(s)
    if typ != ERROR or needle not in body.decode(errors="replace"):
        fail(f"{what}: expected an ERROR naming '{needle}', got type {typ}: {body!r}")
    typ2, _ = recv(s)
    if typ2 is not None:
        fail(f"{what}: the server did not close the connection")
    s.close()
    print(f"ok: {what}: {body.decode().rstrip(chr(0))}")

s = conn(); send(s, HELLO, b"\0" * 56, magic=0x12345678); expect_error("bad magic", s, "not an rtgs-vp wire message")
s = conn(); send(s, HELLO, b"\0" * 56, ver=7); expect_error("wrong protocol version", s, "version 7")
s = conn(); send(s, HELLO, b"", length=(64 << 20) + 1); expect_error("oversized message", s, "exceeds the limit")
s = conn(); send(s, REG_READ, struct.pack("<I", 0)); expect_error("no HELLO first", s, "first message must be HELLO")
s = conn(); hello(s); send(s, 77); expect_error("unknown type", s, "unknown message type 77")
s = conn(); hello(s); send(s, REG_READ, b"\0\0"); expect_error("short payload", s, "REG_READ carries 2 bytes, expects 4")

# refused accesses keep the session; a refused / truncated write changes nothing
s = conn(); hello(s)
send(s, REG_READ, struct.pack("<I", 0x2000))
typ, body = recv(s)
st, = struct.unpack("<i", body[:4])
if st != -1 or b"outside the register block" not in body:
    fail(f"register access outside the device not refused: {body!r}")
send(s, MEM_WRITE, struct.pack("<Q", 0xF0000000) + b"x" * 16)
typ, body = recv(s)
if struct.unpack("<i", body[:4])[0] != -1 or b"outside DRAM" not in body:
    fail(f"memory write outside DRAM not refused: {body!r}")
marker = b"rtgs-marker-0123"
addr = 0x00800000
send(s, MEM_WRITE, struct.pack("<Q", addr) + marker)
typ, body = recv(s)
if struct.unpack("<i", body[:4])[0] != 0:
    fail("in-DRAM write refused")
send(s, MEM_WRITE, struct.pack("<Q", 0x3FFFFFF0 + 0x100) + b"y" * 32)  # crosses the end of DRAM
typ, body = recv(s)
if struct.unpack("<i", body[:4])[0] != -1:
    fail("a write past the end of DRAM was not refused")
print("ok: accesses outside the device refused, the session goes on")
send(s, BYE); recv(s); s.close()

s = conn(); hello(s)
send(s, MEM_WRITE, struct.pack("<Q", addr) + b"Z" * 4, length=8 + 64)  # 12 of 72 bytes, then gone
s.close()
time.sleep(0.2)
s = conn(); hello(s)
send(s, MEM_READ, struct.pack("<QQ", addr, len(marker)))
typ, body = recv(s)
if body[16:] != marker:
    fail(f"a truncated write changed memory: {body[16:]!r}")
send(s, BYE); recv(s); s.close()
print("ok: truncated write: nothing written")

s = conn(); hello(s)
send(s, MEM_WRITE, struct.pack("<Q", addr) + b"Q" * 8, length=8 + 64)  # stalls inside a message
typ, body = recv(s)  # the server gives up after --message-timeout and closes
if typ is not None:
    fail(f"a stalled message got an answer: {typ} {body!r}")
s.close()
print("ok: a message stalled halfway is dropped after the message timeout")

r = run_client()
if r.returncode != 0 or r.stdout.count("frame ") != 3:
    fail(f"the client after the bad messages did not run: {r.stderr}")
srv.wait(timeout=120)
if srv.returncode != 0:
    fail(f"serve exited with {srv.returncode}")
log.close()
text = open(os.path.join(out, "serve.log")).read()
j = json.load(open(os.path.join(out, "serve.json")))
ended = [c["ended"] for c in j["clients"]]
if len(ended) != n_clients:
    fail(f"serve.json lists {len(ended)} clients, expected {n_clients}: {ended}")
if not ended[1].startswith("disconnected without BYE") or "was EXECUTING" not in text:
    fail(f"the crash was not reported as mid-frame: {ended[1]}; log:\n{text}")
for i in (0, 2, 9, 11, 13):
    if ended[i] != "bye":
        fail(f"client {i + 1} ended '{ended[i]}'")
if not any("truncated" in e or "closed inside" in e for e in ended):
    fail(f"no truncated message reported: {ended}")
if not any("incomplete after" in e for e in ended):
    fail(f"no stalled message reported: {ended}")
print(f"ok: serve.json lists {n_clients} clients: " + "; ".join(ended))
