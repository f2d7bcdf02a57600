# Generated at build time for both vendors by common/dds (idlc, fastddsgen); nothing generated is committed.
