// The sensor's topics over the Foxglove WebSocket protocol: channels subscribed by topic, their ROS 1 messages
// decoded with the definitions the server advertises, and the server's parameters (the controls).
import { FoxgloveClient, type Channel, type IWebSocket, type Parameter, type ParameterValue } from "@foxglove/ws-protocol";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg-serialization";

export type Handler = (message: any, stampNs: bigint) => void;

export class Connection {
  private readonly client: FoxgloveClient;
  private readonly handlers = new Map<string, Handler>();
  private readonly readers = new Map<number, { topic: string; reader: MessageReader }>();
  private readonly subscriptions = new Map<number, string>(); // subscription id -> topic
  private readonly channels = new Map<string, Channel>();
  readonly parameters = new Map<string, ParameterValue>();
  onParameters: () => void = () => {};
  onState: (state: string) => void = () => {};

  constructor(url: string) {
    // The DOM's WebSocket is the client's IWebSocket but for SharedArrayBuffer in send()'s type.
    const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) as unknown as IWebSocket;
    this.client = new FoxgloveClient({ ws });
    this.client.on("open", () => this.onState("connected"));
    this.client.on("close", () => this.onState("disconnected"));
    this.client.on("error", () => this.onState("error"));
    this.client.on("serverInfo", (info) => {
      if (info.capabilities.includes("parameters")) {
        this.client.getParameters([], "initial");
        if (info.capabilities.includes("parametersSubscribe")) this.client.subscribeParameterUpdates([]);
      }
    });
    this.client.on("advertise", (channels) => {
      for (const channel of channels) {
        this.channels.set(channel.topic, channel);
        this.readers.set(channel.id, { topic: channel.topic, reader: new MessageReader(parse(channel.schema)) });
        if (this.handlers.has(channel.topic)) this.subscribe(channel);
      }
    });
    this.client.on("message", ({ subscriptionId, timestamp, data }) => {
      const topic = this.subscriptions.get(subscriptionId);
      const handler = topic === undefined ? undefined : this.handlers.get(topic);
      const channel = topic === undefined ? undefined : this.channels.get(topic);
      const reader = channel && this.readers.get(channel.id);
      if (handler && reader) handler(reader.reader.readMessage(data), timestamp);
    });
    this.client.on("parameterValues", ({ parameters }) => {
      for (const p of parameters) this.parameters.set(p.name, p.value);
      this.onParameters();
    });
  }

  /// Calls `handler` with each message on `topic` (subscribed now if advertised, else once it is).
  on(topic: string, handler: Handler): void {
    this.handlers.set(topic, handler);
    const channel = this.channels.get(topic);
    if (channel) this.subscribe(channel);
  }

  setParameter(name: string, value: ParameterValue): void {
    const parameter: Parameter = { name, value };
    this.client.setParameters([parameter], `set-${name}`);
  }

  private subscribe(channel: Channel): void {
    if ([...this.subscriptions.values()].includes(channel.topic)) return;
    this.subscriptions.set(this.client.subscribe(channel.id), channel.topic);
  }
}
