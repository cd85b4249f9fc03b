#!/usr/bin/env bash
# Makes the two base images the Dockerfile starts FROM, locally: no image registry is reachable
# from these machines (see /work/shared/notes/containers.md, "Building and running the
# Dockerfile"). Usage: base_images.sh   (root; needs podman and debootstrap)
#
#   docker.io/library/debian:bookworm       debootstrap --variant=minbase bookworm
#   docker.io/library/debian:bookworm-slim  the same rootfs with Debian's "slim" trimming: no
#                                           documentation, man pages or locales, and a dpkg
#                                           exclude list so that later installs skip them too
#
# These are not Debian's published images (those are made with debuerreotype): the package set
# is minbase's (a little larger than Debian's images), the archive is deb.debian.org's bookworm.
# Cached twice: nothing is done when both images exist in podman's store; otherwise the rootfs
# tarball in $ROTORDEM_CONTAINER_CACHE (default /var/cache/rotordem-container, outside the
# repository) is imported again, and debootstrap runs (about a minute) only when it is missing.
set -euo pipefail

full=docker.io/library/debian:bookworm
slim=docker.io/library/debian:bookworm-slim
if podman image exists "$full" && podman image exists "$slim"; then
  echo "base_images: $full and $slim present"
  exit 0
fi

cache="${ROTORDEM_CONTAINER_CACHE:-/var/cache/rotordem-container}"
mkdir -p "$cache"
tarball="$cache/debian-bookworm-minbase.tar"
slim_tarball="$cache/debian-bookworm-slim.tar"
work=$(mktemp -d "$cache/rootfs.XXXXXX")
trap 'rm -rf "$work"' EXIT

if [ ! -s "$tarball" ] || [ ! -s "$slim_tarball" ]; then
  echo "base_images: debootstrap --variant=minbase bookworm (deb.debian.org)"
  debootstrap --variant=minbase bookworm "$work/rootfs" http://deb.debian.org/debian >"$work/log" 2>&1 \
    || { tail -n 20 "$work/log" >&2; echo "base_images: debootstrap failed" >&2; exit 1; }
  root="$work/rootfs"
  rm -rf "$root"/var/cache/apt/archives/*.deb "$root"/var/lib/apt/lists/* "$root"/var/log/*.log
  # Like Debian's images: apt deletes downloaded packages after installing them.
  printf '%s\n' 'DPkg::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb || true"; };' \
    'APT::Update::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb || true"; };' \
    'Dir::Cache::pkgcache ""; Dir::Cache::srcpkgcache "";' >"$root/etc/apt/apt.conf.d/docker-clean"
  tar --numeric-owner -C "$root" -cf "$tarball.tmp" . && mv "$tarball.tmp" "$tarball"
  # slim: what Debian's slim images leave out, now and for every later dpkg install.
  printf '%s\n' 'path-exclude /usr/share/doc/*' 'path-include /usr/share/doc/*/copyright' \
    'path-exclude /usr/share/man/*' 'path-exclude /usr/share/info/*' \
    'path-exclude /usr/share/locale/*' 'path-include /usr/share/locale/locale.alias' \
    'path-exclude /usr/share/groff/*' 'path-exclude /usr/share/lintian/*' \
    'path-exclude /usr/share/linda/*' >"$root/etc/dpkg/dpkg.cfg.d/docker"
  find "$root/usr/share/doc" -mindepth 1 -not -name copyright -not -type d -delete
  find "$root/usr/share/doc" -mindepth 1 -type d -empty -delete
  rm -rf "$root"/usr/share/man/* "$root"/usr/share/info/* "$root"/usr/share/groff/* \
    "$root"/usr/share/lintian/* "$root"/usr/share/linda/*
  find "$root/usr/share/locale" -mindepth 1 -maxdepth 1 -not -name locale.alias -exec rm -rf {} +
  tar --numeric-owner -C "$root" -cf "$slim_tarball.tmp" . && mv "$slim_tarball.tmp" "$slim_tarball"
fi

podman import --quiet --change 'CMD ["bash"]' "$tarball" "$full" >/dev/null
podman import --quiet --change 'CMD ["bash"]' "$slim_tarball" "$slim" >/dev/null
echo "base_images: imported $full ($(du -h "$tarball" | cut -f1)) and $slim ($(du -h "$slim_tarball" | cut -f1)) from $cache"
