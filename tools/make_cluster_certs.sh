#!/usr/bin/env bash
# Make a private CA and a certificate + key for a Dask scheduler, its workers and a client
# (sil sweep), for a TLS cluster (docs/how-to/secure-a-cluster.md). With openssl only; nothing leaves DIR.
#
#   tools/make_cluster_certs.sh DIR [DAYS]     # default 365 days
#
# Writes DIR/ca.pem (give it to every party), DIR/ca.key (keep it off the cluster: it signs
# new members), and DIR/{scheduler,worker,client}.{pem,key} (each key readable by its owner
# only). Dask checks that each peer's certificate is signed by the CA (mutual TLS); it does
# not check host names, so one worker certificate serves every worker machine.
set -euo pipefail
dir="${1:?usage: tools/make_cluster_certs.sh DIR [DAYS]}"
days="${2:-365}"
command -v openssl >/dev/null || { echo "make_cluster_certs: error: openssl not found (apt-get install openssl)" >&2; exit 2; }
if [ -e "$dir/ca.pem" ]; then
  echo "make_cluster_certs: error: $dir/ca.pem exists; a CA is never overwritten (choose another DIR)" >&2
  exit 2
fi
mkdir -p "$dir"
umask 077
openssl req -x509 -newkey rsa:2048 -nodes -sha256 -days "$days" -subj "/CN=auv-sil-dask-ca" \
  -keyout "$dir/ca.key" -out "$dir/ca.pem" 2>/dev/null
for role in scheduler worker client; do
  openssl req -newkey rsa:2048 -nodes -sha256 -subj "/CN=auv-sil-dask-$role" \
    -keyout "$dir/$role.key" -out "$dir/$role.csr" 2>/dev/null
  printf 'subjectAltName=DNS:localhost,IP:127.0.0.1\nextendedKeyUsage=serverAuth,clientAuth\n' > "$dir/$role.ext"
  openssl x509 -req -sha256 -days "$days" -in "$dir/$role.csr" -CA "$dir/ca.pem" -CAkey "$dir/ca.key" \
    -CAcreateserial -extfile "$dir/$role.ext" -out "$dir/$role.pem" 2>/dev/null
  rm -f "$dir/$role.csr" "$dir/$role.ext"
done
rm -f "$dir/ca.srl"
chmod 644 "$dir/ca.pem" "$dir"/*.pem
echo "make_cluster_certs: wrote $dir/ca.pem, ca.key and {scheduler,worker,client}.{pem,key}"
