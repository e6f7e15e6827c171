// What lcm-spy does with each message, without its window: lcm.spy.LCMTypeDatabase scans the
// CLASSPATH (the same one tools/lcm-spy sets) for LCM types, each event's fingerprint (its
// first 8 bytes) picks the class, and the class's DataInput constructor decodes it. Prints
// "CHANNEL TYPE COUNT" per channel and exits 1 if any event on any channel does not decode.
import java.io.ByteArrayInputStream;
import java.io.DataInputStream;
import java.io.EOFException;
import java.util.TreeMap;

public class SpyDecode {
  public static void main(String[] args) throws Exception {
    if (args.length != 1) {
      System.err.println("usage: SpyDecode LOG");
      System.exit(2);
    }
    lcm.spy.LCMTypeDatabase db = new lcm.spy.LCMTypeDatabase();
    lcm.logging.Log log = new lcm.logging.Log(args[0], "r");
    TreeMap<String, String> type = new TreeMap<>();
    TreeMap<String, Integer> count = new TreeMap<>();
    int failures = 0;
    while (true) {
      lcm.logging.Log.Event e;
      try {
        e = log.readNext();
      } catch (EOFException end) {
        break;
      }
      if (e.channel.equals("LCM_SELF_TEST")) continue;  // LCM's own loopback probe, no type
      String what;
      try {
        DataInputStream in = new DataInputStream(new ByteArrayInputStream(e.data));
        long fingerprint = in.readLong();
        Class<?> cls = db.getClassByFingerprint(fingerprint);
        if (cls == null) {
          what = "UNKNOWN-TYPE";
          ++failures;
        } else {
          cls.getConstructor(java.io.DataInput.class)
              .newInstance(new DataInputStream(new ByteArrayInputStream(e.data)));
          what = cls.getName();
        }
      } catch (Exception ex) {
        what = "DECODE-ERROR";
        ++failures;
      }
      String prev = type.get(e.channel);
      if (prev != null && !prev.equals(what)) what = prev + "|" + what;
      type.put(e.channel, what);
      count.merge(e.channel, 1, Integer::sum);
    }
    for (String ch : type.keySet()) System.out.println(ch + " " + type.get(ch) + " " + count.get(ch));
    System.exit(failures == 0 ? 0 : 1);
  }
}
